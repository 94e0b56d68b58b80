// detour-inspect benchmark (`tools/bench inspect`): how fast a run's log is read, tallied, dumped
// as JSON and written as CSV, with a plain read of the same file (the I/O floor) as the yardstick.
// Markdown on stdout, JSON to --out (default build/bench/inspect.json).
#include <detour/depth_image_t.hpp>
#include <detour/occupancy_grid_t.hpp>
#include <detour/sim_status_t.hpp>
#include <detour/vehicle_state_t.hpp>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <unistd.h>
#include <sstream>
#include <string>
#include <vector>

#include "supervisor/inspect.hpp"

namespace {

using namespace detour;
using namespace detour::inspect;
namespace fs = std::filesystem;

constexpr double kRunSeconds = 10;  // sim length of the synthetic run
constexpr double kMinSeconds = 0.5; // timing window per case

// A run's traffic: state and clock at 100 Hz, 424x240 depth frames at 15 Hz, a 200x200 local map
// at 5 Hz, interleaved in time order as the logger writes them.
void write_run(const std::string& path) {
  record::LogWriter log(path);
  auto put = [&](const char* ch, int64_t t, const std::vector<uint8_t>& d) { log.write(ch, t, d); };
  const int64_t t0 = 1'700'000'000'000'000;
  for (int64_t us = 0; us < static_cast<int64_t>(kRunSeconds * 1e6); us += 10'000) {
    vehicle_state_t v{};
    v.utime = us;
    v.position[0] = us * 1e-6;
    v.orientation[0] = 1;
    put("VEHICLE_STATE", t0 + us, encode_message(v));
    sim_status_t s{};
    s.utime = us;
    s.collision_object = "";
    put("SIM_STATUS", t0 + us + 50, encode_message(s));
    if (us % 70'000 == 0) {
      depth_image_t d{};
      d.utime = us, d.width = 424, d.height = 240, d.data_size = 424 * 240 * 2;
      d.data.assign(static_cast<std::size_t>(d.data_size), 0x12);
      put("DEPTH_IMAGE", t0 + us + 100, encode_message(d));
    }
    if (us % 200'000 == 0) {
      occupancy_grid_t g{};
      g.utime = us, g.width = 200, g.height = 200, g.num_cells = 40'000;
      g.values.assign(40'000, 0);
      put("LOCAL_MAP", t0 + us + 150, encode_message(g));
    }
  }
}

struct Case {
  std::string name;
  double per_s = 0;    // items per second
  std::string unit;    // what an item is
  double mb_per_s = 0; // log bytes per second (0: not a log pass)
};

// Repeats fn for at least kMinSeconds; fn returns the items it handled.
double rate(const std::function<int64_t()>& fn) {
  using clock = std::chrono::steady_clock;
  auto start = clock::now();
  int64_t items = 0;
  double elapsed = 0;
  do {
    items += fn();
    elapsed = std::chrono::duration<double>(clock::now() - start).count();
  } while (elapsed < kMinSeconds);
  return static_cast<double>(items) / elapsed;
}

}  // namespace

int main(int argc, char** argv) {
  std::string out = "build/bench/inspect.json";
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    if (a == "--out" && i + 1 < argc) out = argv[++i];
    else if (a.rfind("--out=", 0) == 0) out = a.substr(6);
    else {
      std::fprintf(stderr, "usage: inspect_bench [--out FILE]\n");
      return 2;
    }
  }
  fs::path dir = fs::temp_directory_path() / ("inspect_bench_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::string log_path = (dir / "run.lcm").string();
  write_run(log_path);
  const double log_mb = static_cast<double>(fs::file_size(log_path)) / 1e6;
  int64_t events = 0;
  read_log(log_path, [&](const LogEvent&) { return ++events, true; });

  std::vector<Case> cases;
  auto log_case = [&](const std::string& name, const std::function<void()>& pass) {
    double passes = rate([&] { return pass(), int64_t{1}; });
    cases.push_back({name, passes * static_cast<double>(events), "events", passes * log_mb});
  };
  log_case("file read, 1 MiB chunks (yardstick)", [&] {
    std::ifstream f(log_path, std::ios::binary);
    std::vector<char> buf(1 << 20);
    while (f.read(buf.data(), static_cast<std::streamsize>(buf.size())) || f.gcount() > 0) {
    }
  });
  log_case("read_log", [&] { read_log(log_path, [](const LogEvent&) { return true; }); });
  log_case("channel table (read + decode check)", [&] { log_traffic(log_path, TimeBase::kReceive); });
  log_case("channel table, sim time", [&] { log_traffic(log_path, TimeBase::kSim); });

  auto msg_case = [&](const std::string& name, const std::vector<uint8_t>& msg, bool json) {
    const TypeInfo& t = *decodable_type(msg.data(), msg.size());
    std::string s;
    double r = rate([&] {
      for (int k = 0; k < 100; ++k) {
        s.clear();
        if (json) to_json(t, msg.data(), static_cast<int>(msg.size()), s);
        else csv_row(t, msg.data(), static_cast<int>(msg.size()), s);
      }
      return int64_t{100};
    });
    cases.push_back({name, r, "messages", 0});
  };
  vehicle_state_t v{};
  v.yaw = 0.123456789;
  msg_case("JSON vehicle_state_t", encode_message(v), true);
  msg_case("CSV row vehicle_state_t", encode_message(v), false);
  occupancy_grid_t g{};
  g.num_cells = 40'000;
  g.values.assign(40'000, 30);
  msg_case("JSON occupancy_grid_t 200x200", encode_message(g), true);
  depth_image_t d{};
  d.data_size = 424 * 240 * 2;
  d.data.assign(static_cast<std::size_t>(d.data_size), 1);
  msg_case("JSON depth_image_t 424x240 (length only)", encode_message(d), true);

  std::ostringstream sink;
  double dumps = rate([&] {
    sink.str("");
    DumpOptions opt;
    opt.channel = "VEHICLE_STATE";
    opt.json = true;
    return dump(log_path, opt, sink).written;
  });
  cases.push_back({"dump --json VEHICLE_STATE (whole log)", dumps, "messages", 0});
  fs::remove_all(dir);

  std::printf("inspect_bench: synthetic %.0f s run, %lld events, %.1f MB\n\n", kRunSeconds,
              static_cast<long long>(events), log_mb);
  std::printf("| case | rate | unit/s | log MB/s |\n|:--|--:|:--|--:|\n");
  for (const Case& c : cases)
    std::printf("| %s | %.0f | %s | %s |\n", c.name.c_str(), c.per_s, c.unit.c_str(),
                c.mb_per_s > 0 ? std::to_string(static_cast<int>(c.mb_per_s)).c_str() : "-");

  fs::path out_path(out);
  if (out_path.has_parent_path()) fs::create_directories(out_path.parent_path());
  std::ofstream js(out);
  js << "{\"bench\":\"inspect\",\"run_seconds\":" << kRunSeconds << ",\"events\":" << events
     << ",\"log_mb\":" << log_mb << ",\"cases\":[";
  for (std::size_t i = 0; i < cases.size(); ++i)
    js << (i ? "," : "") << "{\"name\":" << json_escape(cases[i].name) << ",\"per_s\":" << cases[i].per_s
       << ",\"unit\":" << json_escape(cases[i].unit) << ",\"log_mb_per_s\":" << cases[i].mb_per_s << "}";
  js << "]}\n";
  if (!js) {
    std::fprintf(stderr, "inspect_bench: cannot write %s\n", out.c_str());
    return 1;
  }
  std::fprintf(stderr, "wrote %s\n", out.c_str());
  return 0;
}
