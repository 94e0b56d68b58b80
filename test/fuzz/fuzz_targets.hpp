// The fuzz targets' bodies, shared by the libFuzzer mains (fuzz_main.cpp, clang only) and the
// GoogleTest replay of test/fuzz/regressions/ and the corpora (fuzz_regression_test.cpp, any compiler).
#pragma once

#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace detour::fuzz {

// A property the target checks was broken (a round trip differs, a count is off...). Thrown, not
// aborted on, so that the regression test can name the input; fuzz_main.cpp turns it into an abort.
class Violation : public std::logic_error {
 public:
  using std::logic_error::logic_error;
};

// Every LCM type by the first byte (low 7 bits: the type; high bit: prepend the type's fingerprint
// to the rest, so the fuzzer need not find it): the Bus's decode_message() and detour-inspect's
// converters must agree, never crash, and what decodes must re-encode to the same bytes.
int fuzz_lcm_decode(const uint8_t* data, std::size_t size);
// A memq:// Bus with a typed subscription per type: the first byte picks the channel (as above), the
// rest is published raw; handle(0) must dispatch it once, as a message or a counted decode error.
int fuzz_bus_dispatch(const uint8_t* data, std::size_t size);
// A scenario document (YAML text; lines "#set key=value" are also applied as --set overrides),
// loaded strictly into WorldSpec, the mission (and its waypoints), MasterOptions and MapperOptions:
// only config::Error may come out.
int fuzz_config(const uint8_t* data, std::size_t size);
// A `world:` document: WorldSpec, World (Bullet bodies) and exact clearance and rays.
int fuzz_world(const uint8_t* data, std::size_t size);
// Binary: a mission spec (survey polygon, camera, overlaps; or waypoints) from bytes, in the
// loader's ranges: build_mission() returns quickly a bounded, finite mission, or throws config::Error.
int fuzz_survey(const uint8_t* data, std::size_t size);

// An LCM log file (the bytes written to a temporary file): detour-inspect's tolerant reader, its
// channel statistics, JSON/text dumps and CSV must cope with any damage, reporting it in the summary.
int fuzz_inspect_log(const uint8_t* data, std::size_t size);

struct Target {
  const char* name;  // corpus/<name>/ and regressions/<name>/
  int (*run)(const uint8_t* data, std::size_t size);
};
const std::vector<Target>& targets();

}  // namespace detour::fuzz
