// The run manifest (run_manifest.hpp).
#include "supervisor/run_manifest.hpp"

#include <sys/utsname.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iomanip>
#include <sstream>
#include <thread>

#include <detour/registry.hpp>

#include "supervisor/inspect.hpp"
#include "supervisor/sweep.hpp"

namespace fs = std::filesystem;

namespace detour::supervisor {
namespace {

std::string shell_line(const std::string& cmd) {
  std::string out;
  if (FILE* p = popen(cmd.c_str(), "r")) {
    char buf[256];
    while (fgets(buf, sizeof buf, p)) out += buf;
    pclose(p);
  }
  while (!out.empty() && (out.back() == '\n' || out.back() == ' ')) out.pop_back();
  return out;
}

std::string type_hashes_json() {
  std::ostringstream o;
  o << "{";
  const char* sep = "";
  registry::for_each_type([&](const auto* tag) {
    using Msg = std::remove_cvref_t<decltype(*tag)>;
    char buf[32];
    std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(Msg::getHash()));
    o << sep << "\"" << registry::Type<Msg>::name << "\": \"" << buf << "\"";
    sep = ", ";
  });
  o << "}";
  return o.str();
}

}  // namespace

std::string yaml_to_json(const YAML::Node& n) {
  std::ostringstream o;
  if (n.IsMap()) {
    o << "{";
    bool first = true;
    for (auto it = n.begin(); it != n.end(); ++it) {
      o << (first ? "" : ", ") << inspect::json_escape(it->first.as<std::string>()) << ": " << yaml_to_json(it->second);
      first = false;
    }
    o << "}";
  } else if (n.IsSequence()) {
    o << "[";
    for (std::size_t i = 0; i < n.size(); ++i) o << (i ? ", " : "") << yaml_to_json(n[i]);
    o << "]";
  } else if (n.IsScalar()) {
    const std::string& s = n.Scalar();
    char* end = nullptr;
    std::strtod(s.c_str(), &end);
    bool number = !s.empty() && end && *end == '\0' && s != "nan" && s != ".nan" && s.find_first_of("xX") == std::string::npos;
    if (number) o << s;
    else if (s == "true" || s == "false") o << s;
    else o << inspect::json_escape(s);
  } else {
    o << "null";
  }
  return o.str();
}

void Manifest::write(const fs::path& dir) const {
  utsname u{};
  uname(&u);
  // Asked once per process: the manifest is written three times per run.
  const std::string& git_revision = source_git_revision();
  static const bool git_dirty = !shell_line("git -C '" DETOUR_SOURCE_DIR "' status --porcelain 2>/dev/null | head -1").empty();
  std::ostringstream o;
  o << "{\n  \"tool\": \"detour-supervisor\",\n"
    << "  \"git_revision\": " << inspect::json_escape(git_revision) << ",\n"
    << "  \"git_dirty\": " << (git_dirty ? "true" : "false") << ",\n"
    << "  \"scenario\": " << inspect::json_escape(scenario_file) << ",\n"
    << "  \"run_id\": " << run_id << ",\n  \"seed\": " << seed << ",\n"
    << "  \"started_at\": " << inspect::json_escape(started_at) << ",\n"
    << "  \"host\": {\"name\": " << inspect::json_escape(u.nodename) << ", \"system\": " << inspect::json_escape(std::string(u.sysname) + " " + u.release)
    << ", \"machine\": " << inspect::json_escape(u.machine) << ", \"cpu_model\": " << inspect::json_escape(cpu_model())
    << ", \"cores\": " << std::thread::hardware_concurrency() << "},\n"
    << "  \"lockstep\": " << (lockstep ? "true" : "false") << ",\n"
    << "  \"lcm_url\": " << inspect::json_escape(lcm_url) << ",\n"
    << "  \"message_types\": " << type_hashes_json() << ",\n"
    << "  \"partial\": " << (partial ? "true" : "false") << ",\n"
    << "  \"outcome\": " << inspect::json_escape(outcome) << ",\n"
    << "  \"detail\": " << inspect::json_escape(detail) << ",\n"
    << "  \"wall_time_s\": " << wall_s << ",\n"
    << "  \"events\": [";
  for (std::size_t i = 0; i < events.size(); ++i) {
    const Event& e = events[i];
    o << (i ? ",\n    " : "\n    ") << std::fixed << std::setprecision(3) << "{\"wall_s\": " << e.wall_s
      << ", \"run_s\": " << e.run_s << ", \"kind\": " << inspect::json_escape(e.kind)
      << ", \"component\": " << inspect::json_escape(e.component) << ", \"detail\": " << inspect::json_escape(e.detail)
      << "}";
  }
  o << "],\n  \"faults\": " << faults_json << ",\n  \"messages\": " << messages_json
    << ",\n  \"latency_ms\": " << latency_json << ",\n  \"udp\": " << udp_json << ",\n  \"config\": " << config_json << "\n}\n";
  fs::path tmp = dir / "manifest.json.tmp";
  std::ofstream(tmp) << o.str();
  fs::rename(tmp, dir / "manifest.json");  // atomic: a killed run never leaves half a manifest
}

}  // namespace detour::supervisor
