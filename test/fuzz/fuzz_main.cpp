// libFuzzer entry point for one target, chosen at build time (DETOUR_FUZZ_TARGET, see CMakeLists.txt).
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <typeinfo>

#include "test/fuzz/fuzz_targets.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  // An exception out of a target is a finding: report it and abort so libFuzzer keeps the input.
  try {
    return detour::fuzz::DETOUR_FUZZ_TARGET(data, size);
  } catch (const detour::fuzz::Violation& v) {
    std::fprintf(stderr, "==detour-fuzz== property violated: %s\n", v.what());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "==detour-fuzz== uncaught %s: %s\n", typeid(e).name(), e.what());
  }
  std::abort();
}
