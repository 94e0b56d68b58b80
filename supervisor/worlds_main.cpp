// detour-worlds: writes seeded, reproducible generated worlds (scenario YAML + PNG), each checked to have a
// shortest safe route with d_safe (supervisor/world_gen.hpp). tools/worlds builds and runs it.
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>
#include <vector>

#include "components/core/config.hpp"
#include "supervisor/world_gen.hpp"

using namespace detour;
using namespace detour::supervisor;

namespace {

constexpr const char* kUsage =
    "usage: detour-worlds --kind KIND --seed N [--mission line|survey] [--altitude A] [--speed V]\n"
    "                     [--set key=value ...] [--out DIR] [--config-dir DIR]\n"
    "       detour-worlds --kinds all|K1,K2 --seeds 1-5|1,3,7 [...]   many worlds\n"
    "       detour-worlds --list | --help\n"
    "Writes DIR/<kind>-s<seed>-<mission>-a<altitude>.yaml (a scenario: tools/run PATH flies it) and .png.\n"
    "Every world has a collision-free route with d_safe on the true geometry, or it is regenerated\n"
    "(--set max_attempts=N); --set takes any knob of --help-knobs. Default --out runs/worlds.\n"
    "Exit status: 0 written, 1 no valid world, 2 usage.\n";

[[noreturn]] void usage_error(const std::string& what) {
  std::fprintf(stderr, "detour-worlds: %s (see --help)\n", what.c_str());
  std::exit(2);
}

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::string cur;
  for (char c : s) {
    if (c == sep) out.push_back(cur), cur.clear();
    else cur += c;
  }
  out.push_back(cur);
  return out;
}

int to_int(const std::string& s, const std::string& flag) {
  try {
    std::size_t used = 0;
    const int v = std::stoi(s, &used);
    if (used == s.size()) return v;
  } catch (const std::exception&) {
  }
  usage_error(flag + ": '" + s + "' is not a whole number");
}

// "1-5" or "1,3,7" (or a mix: "1-3,9").
std::vector<int> parse_seeds(const std::string& s) {
  std::vector<int> out;
  for (const auto& part : split(s, ',')) {
    const auto dash = part.find('-', 1);
    if (dash == std::string::npos) {
      out.push_back(to_int(part, "--seeds"));
      continue;
    }
    const int a = to_int(part.substr(0, dash), "--seeds"), b = to_int(part.substr(dash + 1), "--seeds");
    if (b < a || b - a > 10000) usage_error("--seeds: bad range '" + part + "'");
    for (int i = a; i <= b; ++i) out.push_back(i);
  }
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> kinds, sets;
  std::vector<int> seeds;
  std::string out = "runs/worlds", config_dir = DETOUR_SOURCE_DIR "/config";
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) usage_error(a + " needs a value");
      return argv[++i];
    };
    if (a == "-h" || a == "--help") {
      std::fputs(kUsage, stdout);
      return 0;
    } else if (a == "--help-knobs") {
      WorldGenOptions o;
      for (const auto& p : config::describe(o))
        std::printf("%-20s %-7s %-10s %-18s %s\n", p.key.c_str(), p.type.c_str(), p.value.c_str(), p.range.c_str(), p.doc.c_str());
      return 0;
    } else if (a == "--list") {
      for (const auto& k : world_kinds()) std::printf("%-10s %s\n", k.c_str(), world_kind_description(k).c_str());
      return 0;
    } else if (a == "--kind" || a == "--kinds") {
      const std::string v = value();
      kinds = v == "all" ? world_kinds() : split(v, ',');
    } else if (a == "--seed" || a == "--seeds") {
      seeds = parse_seeds(value());
    } else if (a == "--mission") {
      sets.push_back("mission=" + value());
    } else if (a == "--altitude") {
      sets.push_back("altitude_m=" + value());
    } else if (a == "--speed") {
      sets.push_back("speed_mps=" + value());
    } else if (a == "--set") {
      sets.push_back(value());
    } else if (a == "--out") {
      out = value();
    } else if (a == "--config-dir") {
      config_dir = value();
    } else {
      usage_error("unexpected argument '" + a + "'");
    }
  }
  if (kinds.empty()) usage_error("--kind KIND (or --kinds all) is required; --list shows the kinds");
  if (seeds.empty()) seeds = {1};
  for (const auto& k : kinds) {
    bool known = false;
    for (const auto& w : world_kinds()) known = known || w == k;
    if (!known) usage_error("unknown kind '" + k + "'; --list shows the kinds");
  }
  // The knobs go through the strict config loader: unknown keys and out-of-range values are named.
  WorldGenOptions base;
  try {
    config::Document doc = config::Document::from_string("{}", "--set");
    for (const auto& s : sets) {
      if (s.find('=') == std::string::npos) usage_error("--set '" + s + "': expected key=value");
      doc.apply_set(s);
    }
    config::load(doc.root(), base);
  } catch (const config::Error& e) {
    usage_error(e.what());
  }
  int failures = 0;
  for (const auto& k : kinds) {
    for (int seed : seeds) {
      WorldGenOptions o = base;
      o.kind = k;
      o.seed = seed;
      try {
        const GeneratedWorld g = generate_world(o);
        const std::string path = write_generated(g, out, config_dir);
        std::printf("%s  route %.1f m  (%zu obstacles, attempt %d, %zu waypoints skipped)\n", path.c_str(),
                    g.route.length_m, g.world.obstacles.size(), g.attempts, g.route.skipped.size());
      } catch (const std::exception& e) {
        std::fprintf(stderr, "detour-worlds: %s\n", e.what());
        ++failures;
      }
    }
  }
  return failures ? 1 : 0;
}
