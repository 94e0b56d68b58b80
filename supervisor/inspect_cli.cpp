// detour-inspect: lcm-spy / rosbag-info style inspection without a GUI — channel statistics of a
// log or of the live bus, and decoded messages as text, JSON lines or CSV. The program's logic; its
// main (components/inspect_main.cpp) passes the live bus's transport.
#include <algorithm>
#include <atomic>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>

#include <fcntl.h>
#include <unistd.h>

#include "supervisor/inspect_cli.hpp"

#include "components/bus.hpp"
#include "supervisor/flight_problems.hpp"
#include "supervisor/inspect.hpp"
#include "supervisor/mcap_export.hpp"

namespace {

using namespace detour::inspect;

constexpr const char* kUsage = R"(usage:
  detour-inspect LOG [--sim-time]
      channel table of an LCM log: channel, type, count, Hz, jitter (std dev of the
      inter-arrival time), bandwidth, undecodable messages
  detour-inspect --live [--seconds N] [--lcm-url URL] [--sim-time]
      the same table for the live bus, listening N seconds (default 5; Ctrl-C stops early)
  detour-inspect dump LOG [--channel X] [--json] [--limit N] [--bytes]
      decoded messages (all channels unless --channel), readable or one JSON object a line
  detour-inspect csv LOG --channel X [--out FILE]
      one CSV row per message of channel X (fixed arrays as name_0, name_1, ...; variable
      arrays by their length field only) to FILE or stdout
  detour-inspect mcap LOG -o FILE.mcap [--scenario FILE] [--no-depth]
      an MCAP file for Foxglove / Rerun: every channel as JSON (JSON Schema from lcmtypes/),
      plus foxglove.Grid, SceneUpdate, FrameTransform, RawImage and Log topics; log time = sim
      time. Obstacles come from the run folder's manifest.json / scenario.yaml (or --scenario).
      A damaged log gives an MCAP of everything readable, says where reading stopped, exit 1
  detour-inspect problems LOG --out DIR [--every S] [--max N] [--name PREFIX] [--all]
      planner benchmark problems (planner_bench --problems DIR): the LOCAL_MAP each plan was made
      on (square inflation, rim, unknown cells as recorded), the vehicle position as start and the
      PLAN_REQUEST's target, one per map, at most one every S s of sim time (default 2), at most
      N (default 10; 0 = all); maps without any path and, unless --all, maps where the start sees
      the target are left out. Files DIR/PREFIX-tSSS.S.problem (PREFIX: the run folder's name)

columns: Hz = 1 / mean inter-arrival time over the channel's span; jitter = standard deviation
of the inter-arrival times [ms]; KB/s = Hz x mean message size / 1024 (as lcm-spy); undecodable =
unknown fingerprint, failed decode or bytes left over. "-" when a channel has fewer than 2 messages.

options:
  --sim-time     rates from the messages' utime (sim time) instead of the receive time
  --seconds N    live: listening time [s]
  --lcm-url URL  live: LCM URL (default $DETOUR_LCM_URL, else the detour default bus)
  --channel X    exact channel name
  --json         dump: JSON lines {"channel","timestamp","type","size","msg":{...}}
  --limit N      dump: at most N messages
  --bytes        dump: byte arrays in full (default: their length only)
  --out FILE     csv: write to FILE instead of stdout; mcap: the output file (also -o)
  --scenario F   mcap: the scenario (world section) whose obstacles are drawn
  --no-depth     mcap: leave depth frames out of /depth (the DEPTH_IMAGE JSON stays)
  --every S      problems: sim seconds between two problems
  --max N        problems: at most N problems
  --name PREFIX  problems: file name prefix
  --all          problems: keep maps where the straight line is free too
  -h, --help     this text

exit codes: 0 fine, 1 bad or damaged input, 2 bad command line
)";

struct Args {
  std::string command = "stats";  // stats | live | dump | csv
  std::string log, channel, out, lcm_url, scenario, name;
  bool sim_time = false, json = false, bytes = false, no_depth = false, all = false;
  double seconds = 5, every = 2;
  int64_t limit = -1, max = 10;
};

double parse_number(const std::string& key, const std::string& v, double lo) {
  char* end = nullptr;
  double d = std::strtod(v.c_str(), &end);
  if (v.empty() || *end != '\0' || !(d >= lo) || d > 1e9)
    throw UsageError(key + ": expected a number >= " + std::to_string(static_cast<int64_t>(lo)) + ", got '" + v + "'");
  return d;
}

int64_t parse_count(const std::string& key, const std::string& v) {
  const int64_t n = static_cast<int64_t>(parse_number(key, v, 0));
  if (static_cast<double>(n) != std::strtod(v.c_str(), nullptr)) throw UsageError(key + ": expected a whole number, got '" + v + "'");
  return n;
}

Args parse(int argc, char** argv) {
  Args a;
  const char* env_url = std::getenv("DETOUR_LCM_URL");
  a.lcm_url = env_url && *env_url ? env_url : detour::kDefaultLcmUrl;
  std::vector<std::string> positional;
  std::vector<std::string> given;  // options, to reject those that do not fit the command
  // The options that take no value, and those whose value is kept as given.
  const std::map<std::string, bool*> flags = {
      {"--sim-time", &a.sim_time}, {"--json", &a.json}, {"--bytes", &a.bytes}, {"--no-depth", &a.no_depth}, {"--all", &a.all}};
  const std::map<std::string, std::string*> texts = {
      {"--name", &a.name}, {"--scenario", &a.scenario}, {"--lcm-url", &a.lcm_url}, {"--channel", &a.channel}};
  for (int i = 1; i < argc; ++i) {
    std::string arg = argv[i], value;
    bool has_value = false;
    if (auto eq = arg.find('='); arg.rfind("--", 0) == 0 && eq != std::string::npos) {
      value = arg.substr(eq + 1);
      arg = arg.substr(0, eq);
      has_value = true;
    }
    auto take = [&]() -> std::string {
      if (has_value) return value;
      if (i + 1 >= argc) throw UsageError(arg + " needs a value");
      return argv[++i];
    };
    if (arg == "-h" || arg == "--help") {
      std::cout << kUsage;
      std::exit(0);
    } else if (arg == "--live") {
      a.command = "live";
    } else if (auto f = flags.find(arg); f != flags.end()) {
      if (has_value) throw UsageError(arg + " takes no value");
      *f->second = true;
    } else if (auto t = texts.find(arg); t != texts.end()) {
      *t->second = take();
    } else if (arg == "--every") {
      a.every = parse_number(arg, take(), 0);
    } else if (arg == "--max") {
      a.max = parse_count(arg, take());
    } else if (arg == "--seconds") {
      a.seconds = parse_number(arg, take(), 0);
      if (a.seconds <= 0) throw UsageError("--seconds: must be > 0");
    } else if (arg == "--limit") {
      a.limit = parse_count(arg, take());
    } else if (arg == "--out" || arg == "-o") {
      arg = "--out";
      a.out = take();
    } else if (arg.size() > 1 && arg[0] == '-') {
      throw UsageError("unknown option " + arg + " (see --help)");
    } else {
      positional.push_back(arg);
      continue;
    }
    given.push_back(arg);
  }
  if (a.command != "live" && !positional.empty() && (positional[0] == "dump" || positional[0] == "csv" || positional[0] == "mcap" ||
                                                   positional[0] == "problems")) {
    a.command = positional[0];
    positional.erase(positional.begin());
  }
  std::vector<std::string> allowed = {"--sim-time"};
  if (a.command == "live") {
    allowed = {"--live", "--sim-time", "--seconds", "--lcm-url"};
    if (!positional.empty()) throw UsageError("--live takes no LOG (got '" + positional[0] + "')");
  } else {
    if (positional.empty()) throw UsageError("missing LOG (see --help)");
    if (positional.size() > 1) throw UsageError("unexpected argument '" + positional[1] + "'");
    a.log = positional[0];
    if (a.command == "dump") allowed = {"--channel", "--json", "--limit", "--bytes"};
    if (a.command == "csv") allowed = {"--channel", "--out"};
    if (a.command == "csv" && a.channel.empty()) throw UsageError("csv needs --channel X");
    if (a.command == "mcap") allowed = {"--out", "--scenario", "--no-depth"};
    if (a.command == "mcap" && a.out.empty()) throw UsageError("mcap needs -o FILE.mcap");
    if (a.command == "problems") allowed = {"--out", "--every", "--max", "--name", "--all"};
    if (a.command == "problems" && a.out.empty()) throw UsageError("problems needs --out DIR");
  }
  for (const std::string& g : given)
    if (std::find(allowed.begin(), allowed.end(), g) == allowed.end())
      throw UsageError(g + " does not apply to " + (a.command == "stats" ? "the channel table" : a.command));
  return a;
}

std::atomic<bool> g_stop{false};

// Runs fn with stderr going to a pipe and returns what was written there: lcm reports a bad URL
// on stderr itself, and the user should see one line, not two.
template <class F>
std::string capture_stderr(F&& fn) {
  int saved = ::dup(2);
  int p[2];
  if (saved < 0 || ::pipe(p) != 0) {
    if (saved >= 0) ::close(saved);
    fn();
    return "";
  }
  std::fflush(stderr);
  ::dup2(p[1], 2);
  ::close(p[1]);
  fn();  // does not throw; lcm's few error lines fit in the pipe's buffer
  std::fflush(stderr);
  ::dup2(saved, 2);
  ::close(saved);
  std::string text;
  char buf[512];
  ::fcntl(p[0], F_SETFL, O_NONBLOCK);
  for (ssize_t n; (n = ::read(p[0], buf, sizeof buf)) > 0;) text.append(buf, static_cast<std::size_t>(n));
  ::close(p[0]);
  return text;
}

// Prints the log's damage (if any) as the one error line; returns the exit code.
int report(const Args& a, const LogSummary& log) {
  std::string problem = log.problem();
  if (problem.empty()) return 0;
  std::cerr << "detour-inspect: " << a.log << ": " << problem << "\n";
  return 1;
}

int export_mcap(const Args& a) {
  std::string note;
  std::vector<detour::sim::Obstacle> obstacles =
      a.scenario.empty() ? detour::mcap::run_obstacles(std::filesystem::path(a.log).parent_path().string(), &note)
                         : detour::mcap::scenario_obstacles(a.scenario);
  if (!note.empty()) std::cerr << "detour-inspect: " << note << "\n";
  detour::mcap::ExportOptions opt;
  opt.convert.depth_images = !a.no_depth;
  detour::mcap::ExportResult r = detour::mcap::export_log(a.log, a.out, opt, obstacles);
  int64_t lcm = 0;
  for (const auto& [ch, n] : r.lcm_messages) lcm += n;
  std::cerr << a.out << ": " << r.written << " messages (" << lcm << " LCM messages on " << r.lcm_messages.size()
            << " channels, " << obstacles.size() << " obstacles)\n";
  for (const auto& [ch, n] : r.undecodable_by_channel)
    std::cerr << "detour-inspect: left out " << n << " undecodable messages on " << ch << "\n";
  if (r.depth_skipped > 0)
    std::cerr << "detour-inspect: " << r.depth_skipped << " depth frames of an encoding foxglove.RawImage cannot hold are not in /depth\n";
  if (r.log.truncated)
    std::cerr << "detour-inspect: " << a.log << ": reading stopped at byte " << r.log.good_bytes << " of "
              << r.log.file_bytes << " after " << r.log.events << " events; the MCAP holds everything before\n";
  return report(a, r.log);
}

int export_problems(const Args& a) {
  namespace fs = std::filesystem;
  detour::inspect::ProblemExtractOptions opt;
  opt.every_s = a.every;
  opt.max_problems = static_cast<int>(std::min<int64_t>(a.max, 1'000'000));
  opt.include_trivial = a.all;
  opt.name_prefix = a.name;
  if (opt.name_prefix.empty()) {
    const fs::path folder = fs::absolute(a.log).parent_path();
    opt.name_prefix = folder.filename().empty() ? "flight" : folder.filename().string();
  }
  detour::inspect::ProblemExtractStats st;
  const std::vector<detour::PlannerProblem> problems = detour::inspect::extract_problems(a.log, opt, &st);
  std::error_code ec;
  fs::create_directories(a.out, ec);
  if (!fs::is_directory(a.out)) throw InputError(a.out + ": cannot create the folder");
  for (const detour::PlannerProblem& p : problems) {
    const std::string path = (fs::path(a.out) / (p.name + ".problem")).string();
    detour::save_problem_file(path, p);
    std::cout << path << "  " << p.grid.width << " x " << p.grid.height << " cells\n";
  }
  std::cerr << "detour-inspect: " << st.kept << " problems from " << st.plans << " plans (" << st.considered
            << " looked at: " << st.trivial << " with a free straight line, " << st.unsolvable << " without any path)\n";
  return report(a, st.log);
}

int run(const Args& a, const detour::TransportFactory& open_transport) {
  TimeBase base = a.sim_time ? TimeBase::kSim : TimeBase::kReceive;
  if (a.command == "live") {
    std::unique_ptr<detour::Bus> bus_ptr;
    std::string error;
    std::string lcm_said = capture_stderr([&] {
      try {
        bus_ptr = std::make_unique<detour::Bus>(open_transport(a.lcm_url));
      } catch (const std::exception& e) {
        error = e.what();
      }
    });
    if (!bus_ptr) {
      if (auto nl = lcm_said.find('\n'); nl != std::string::npos) lcm_said.resize(nl);
      throw InputError(error + (lcm_said.empty() ? "" : " (" + lcm_said + ")"));
    }
    detour::Bus& bus = *bus_ptr;
    std::signal(SIGINT, [](int) { g_stop = true; });
    std::signal(SIGTERM, [](int) { g_stop = true; });
    Traffic t = listen(bus, a.seconds, base, &g_stop, [&] {
      std::cerr << "detour-inspect: listening on " << a.lcm_url << " for " << a.seconds << " s (Ctrl-C stops early)"
                << std::endl;
    });
    std::cout << format_summary("live " + a.lcm_url, t) << "\n\n" << format_table(t.rows());
    return 0;
  }
  if (a.command == "stats") {
    LogSummary log;
    Traffic t = log_traffic(a.log, base, &log);
    std::cout << format_summary(a.log, t) << "\n\n" << format_table(t.rows());
    return report(a, log);
  }
  if (a.command == "dump") {
    DumpOptions opt;
    opt.channel = a.channel;
    opt.json = a.json;
    opt.limit = a.limit;
    opt.convert.full_bytes = a.bytes;
    return report(a, dump(a.log, opt, std::cout).log);
  }
  if (a.command == "mcap") return export_mcap(a);
  if (a.command == "problems") return export_problems(a);
  std::ofstream file;
  ExtractResult r = write_csv(a.log, a.channel, [&]() -> std::ostream& {
    if (a.out.empty()) return std::cout;
    file.open(a.out);
    if (!file) throw InputError(a.out + ": cannot write");
    return file;
  });
  if (file.is_open()) {
    file.close();
    if (!file) throw InputError(a.out + ": write failed");
    std::cerr << a.out << ": " << r.written << " rows\n";
  }
  if (r.skipped > 0) std::cerr << "detour-inspect: skipped " << r.skipped << " undecodable messages on " << a.channel << "\n";
  return report(a, r.log);
}

}  // namespace

int detour::supervisor::inspect_main(int argc, char** argv, const TransportFactory& open_transport) {
  try {
    return run(parse(argc, argv), open_transport);
  } catch (const UsageError& e) {
    std::cerr << "detour-inspect: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "detour-inspect: " << e.what() << "\n";
    return 1;
  }
}
