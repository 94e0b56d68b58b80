// Each component executable reports a bad configuration value by name, in one line, with exit code 2,
// before it opens the bus (so outside a network namespace the error is the value, not the multicast
// refusal). Runs in the main namespace on purpose: a process that got past its checks would refuse
// to open udpm there and say so, which the test catches.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <string>

#include "supervisor/child_process.hpp"

namespace detour {
namespace {

std::string bin(const std::string& name) {
  const char* d = std::getenv("DETOUR_BIN_DIR");
  return std::string(d ? d : DETOUR_TEST_BIN_DIR) + "/" + name;
}
std::string scenario() { return std::string(DETOUR_TEST_SOURCE_DIR) + "/config/scenarios/world1.yaml"; }

struct BadValue {
  std::string exe, set, expect;
};
void PrintTo(const BadValue& b, std::ostream* os) { *os << b.exe << " --set " << b.set; }

class ConfigErrors : public ::testing::TestWithParam<BadValue> {};

TEST_P(ConfigErrors, NamedInOneLineWithExitCode2BeforeTheBus) {
  const BadValue& b = GetParam();
  // One file per case: cases of one executable run in parallel.
  std::string log = std::string(::testing::TempDir()) + b.exe + "_" + b.set.substr(0, b.set.find('=')) + ".log";
  std::remove(log.c_str());
  ChildProcess p = ChildProcess::spawn({bin(b.exe), "--config", scenario(), "--set", b.set}, SpawnOptions{log});
  auto st = p.wait(10.0);
  ASSERT_TRUE(st.has_value()) << "still running";
  EXPECT_TRUE(st->exited);
  EXPECT_EQ(st->code, 2);
  std::ifstream in(log);
  const std::string all((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(all.find("configuration error"), std::string::npos) << all;
  EXPECT_NE(all.find(b.expect), std::string::npos) << all;
  EXPECT_EQ(all.find("multicast"), std::string::npos) << all;
  EXPECT_EQ(std::count(all.begin(), all.end(), '\n'), 1) << all;
}

INSTANTIATE_TEST_SUITE_P(
    Components, ConfigErrors,
    ::testing::Values(BadValue{"detour-master", "master.look_speed_mps=0", "master.look_speed_mps"},
                      BadValue{"detour-master", "mission.cruise_speed=0", "mission.cruise_speed"},
                      BadValue{"detour-mapper", "mapper.rim_width_m=-2", "mapper.rim_width_m"},
                      BadValue{"detour-planner", "planner.max_rate_hz=-1", "planner.max_rate_hz"},
                      BadValue{"detour-sim", "vehicle.MPC_XY_CRUISE=-4", "vehicle.MPC_XY_CRUISE"},
                      BadValue{"detour-sim", "camera.bogus=1", "unknown key"},
                      BadValue{"detour-planner", "faults.bogus=1", "faults.bogus"}),
    [](const ::testing::TestParamInfo<BadValue>& info) {
      std::string n = info.param.exe.substr(7) + "_" + info.param.set.substr(0, info.param.set.find('='));
      std::replace(n.begin(), n.end(), '.', '_');
      return n;
    });

}  // namespace
}  // namespace detour
