// detour-view with a real Foxglove client (@foxglove/ws-protocol under Node, test/js/view_client.js):
// messages published on the test's own bus arrive decoded with their values, on the LCM JSON
// topics and the Foxglove ones; a second view on a taken port says so. Each case runs in its
// own private network namespace (both ends inside it).
#include <detour/occupancy_grid_t.hpp>
#include <detour/vehicle_state_t.hpp>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <chrono>
#include <fstream>
#include <thread>

#include "components/bus.hpp"
#include "supervisor/child_process.hpp"
#include "supervisor/inspect_test_util.hpp"

namespace detour {
namespace {

using json = nlohmann::json;
const std::string kJsDir = std::string(DETOUR_TEST_SOURCE_DIR) + "/test/js";

std::string slurp(const std::string& path) {
  std::ifstream in(path);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

TEST(View, FoxgloveClientReceivesVehicleStateAndLocalMapWithTheirValues) {
  auto setup = inspect::testing::run(kJsDir + "/setup");
  ASSERT_EQ(setup.code, 0) << "test/js/setup failed (node/npm missing or the npm registry unreachable): " << setup.out;
  const std::string dir = ::testing::TempDir();
  const std::string view_log = dir + "/view_" + std::to_string(::getpid()) + ".log";
  const std::string client_out = dir + "/view_client_" + std::to_string(::getpid()) + ".json";
  SpawnOptions vo;
  vo.log_file = view_log;
  ChildProcess view = ChildProcess::spawn({DETOUR_VIEW_EXE, "--port", "8765", "--rate", "0", "--duration", "40"}, vo);
  SpawnOptions co;
  co.log_file = client_out;
  ChildProcess client = ChildProcess::spawn(
      {"/bin/sh", "-c", "cd " + kJsDir + " && exec node view_client.js ws://127.0.0.1:8765 30 VEHICLE_STATE LOCAL_MAP /local_map /tf"},
      co);
  Bus bus(kDefaultLcmUrl);
  vehicle_state_t v{};
  v.utime = 2'500'000;
  v.position[0] = 12.5, v.position[1] = -3.25, v.position[2] = 5.0;
  v.orientation[0] = 1;
  occupancy_grid_t g{};
  g.utime = 2'400'000;
  g.origin_x = -1.5, g.origin_y = 4.0, g.resolution = 0.2, g.width = 3, g.height = 2, g.num_cells = 6;
  g.values = {-1, 0, 30, 80, 100, 0};
  std::optional<ExitStatus> done;
  for (int i = 0; i < 35 * 20 && !(done = client.wait(0.0)); ++i) {  // until the client has it all (≤ 35 s)
    bus.publish("VEHICLE_STATE", v);
    bus.publish("LOCAL_MAP", g);
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  if (!done) done = client.wait(5.0);
  ASSERT_TRUE(done.has_value()) << "client still running";
  const std::string out = slurp(client_out);
  ASSERT_EQ(done->code, 0) << out << "\nview: " << slurp(view_log);
  json got = json::parse(out.substr(out.find('{')));
  EXPECT_EQ(got["__serverInfo"], "detour-view");
  EXPECT_EQ(got["VEHICLE_STATE"]["schema"], "detour.vehicle_state_t");
  EXPECT_EQ(got["VEHICLE_STATE"]["timestamp_ns"], "2500000000");
  EXPECT_EQ(got["VEHICLE_STATE"]["msg"]["position"][0].get<double>(), 12.5);
  EXPECT_EQ(got["VEHICLE_STATE"]["msg"]["position"][1].get<double>(), -3.25);
  EXPECT_EQ(got["LOCAL_MAP"]["msg"]["values"], json::array({-1, 0, 30, 80, 100, 0}));
  EXPECT_EQ(got["/local_map"]["schema"], "foxglove.Grid");
  EXPECT_EQ(got["/local_map"]["msg"]["column_count"].get<int>(), 3);
  EXPECT_EQ(got["/local_map"]["msg"]["data"], "/wAeUGQA");  // base64 of the six int8 cells
  EXPECT_EQ(got["/tf"]["msg"]["translation"]["x"].get<double>(), 12.5);
  view.signal(SIGTERM);
  auto vs = view.wait(10.0);
  ASSERT_TRUE(vs.has_value());
  EXPECT_EQ(vs->code, 0) << slurp(view_log);
}

TEST(View, SecondViewOnATakenPortSaysSo) {
  const std::string log1 = ::testing::TempDir() + "/view_taken_" + std::to_string(::getpid()) + ".log";
  SpawnOptions vo;
  vo.log_file = log1;
  ChildProcess first = ChildProcess::spawn({DETOUR_VIEW_EXE, "--port", "8770", "--duration", "30"}, vo);
  for (int i = 0; i < 200 && slurp(log1).find("Foxglove WebSocket on") == std::string::npos; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  ASSERT_NE(slurp(log1).find("Foxglove WebSocket on"), std::string::npos) << slurp(log1);
  auto second = inspect::testing::run(std::string(DETOUR_VIEW_EXE) + " --port 8770 --duration 5");
  EXPECT_EQ(second.code, 1) << second.out;
  EXPECT_NE(second.out.find("127.0.0.1:8770 is taken"), std::string::npos) << second.out;
  auto bad = inspect::testing::run(std::string(DETOUR_VIEW_EXE) + " --join 999999999 --port 8771 --duration 1");
  EXPECT_EQ(bad.code, 1) << bad.out;
  EXPECT_NE(bad.out.find("--join 999999999"), std::string::npos) << bad.out;
  first.signal(SIGTERM);
  EXPECT_TRUE(first.wait(10.0).has_value());
}

}  // namespace
}  // namespace detour
