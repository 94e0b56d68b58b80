// detour-view: a Foxglove WebSocket server (ws-protocol foxglove.websocket.v1) on 127.0.0.1 that
// bridges the bus of a running scenario: the topics of `detour-inspect mcap` (every channel as
// JSON, plus foxglove.Grid / SceneUpdate / FrameTransform / Log; depth frames only with --depth),
// each throttled to --rate messages per second of wall time.
// The bus stays inside the run's private network namespace: the TCP listener is opened first, in
// the namespace the view was started in, then the process enters the run's namespace
// (setns(/proc/PID/ns/net), and its user namespace first when tools/isolate made one) and opens
// LCM there. One thread holds both sockets and polls them in turn. The program's logic; its main
// (components/view_main.cpp) passes the bus's transport.
#include <fcntl.h>
#include <sched.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstring>
#include <iostream>
#include <map>
#include <memory>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

#include "supervisor/view.hpp"

#include "components/bus.hpp"
#include "supervisor/mcap_export.hpp"
#include "supervisor/ws_server.hpp"

namespace {

using json = nlohmann::json;
constexpr const char* kSubprotocol = "foxglove.websocket.v1";

constexpr const char* kUsage = R"(usage: detour-view [--join PID] [--port N] [--rate HZ] [--depth] [--scenario FILE]
                   [--duration S] [--lcm-url URL]
  A Foxglove WebSocket server on ws://127.0.0.1:PORT (default 8765) bridging a run's bus: in
  Foxglove, "Open connection" > "Foxglove WebSocket" > ws://localhost:8765.
  --join PID       enter the network namespace of process PID (a running scenario's component;
                   tools/view finds it) after opening the listener; without it, the bus of the
                   namespace the view runs in
  --port N         TCP port on 127.0.0.1 (default 8765)
  --rate HZ        at most HZ messages per second per topic (default 10; 0 = every message;
                   /log and /scene/obstacles are never throttled)
  --depth          also DEPTH_IMAGE and /depth (foxglove.RawImage): large, off by default
  --scenario FILE  draw the obstacles of FILE's world section on /scene/obstacles
  --duration S     stop after S seconds of wall time (default: until SIGINT / SIGTERM)
  --lcm-url URL    LCM URL (default $DETOUR_LCM_URL, else the detour default bus)
exit codes: 0 stopped, 1 cannot listen / join / open the bus, 2 bad command line
)";

volatile std::sig_atomic_t g_stop = 0;

std::string shortest(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

struct Args {
  int port = 8765;
  int join = 0;
  double rate_hz = 10, duration_s = 0;
  bool depth = false;
  std::string scenario, lcm_url;
};

struct Fail : std::runtime_error {
  int code;
  Fail(int c, const std::string& m) : std::runtime_error(m), code(c) {}
};

double number(const std::string& key, const std::string& v, double lo, double hi) {
  char* end = nullptr;
  double d = std::strtod(v.c_str(), &end);
  if (v.empty() || *end != '\0' || !(d >= lo && d <= hi))
    throw Fail(2, key + ": expected a number in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got '" + v + "'");
  return d;
}

Args parse(int argc, char** argv) {
  Args a;
  const char* env = std::getenv("DETOUR_LCM_URL");
  a.lcm_url = env && *env ? env : detour::kDefaultLcmUrl;
  for (int i = 1; i < argc; ++i) {
    std::string k = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) throw Fail(2, k + " needs a value");
      return argv[++i];
    };
    if (k == "-h" || k == "--help") {
      std::cout << kUsage;
      std::exit(0);
    } else if (k == "--port") {
      a.port = static_cast<int>(number(k, value(), 1, 65535));
    } else if (k == "--join") {
      a.join = static_cast<int>(number(k, value(), 1, 1e9));
    } else if (k == "--rate") {
      a.rate_hz = number(k, value(), 0, 1e4);
    } else if (k == "--duration") {
      a.duration_s = number(k, value(), 0.1, 1e7);
    } else if (k == "--depth") {
      a.depth = true;
    } else if (k == "--scenario") {
      a.scenario = value();
    } else if (k == "--lcm-url") {
      a.lcm_url = value();
    } else {
      throw Fail(2, "unknown argument '" + k + "' (see --help)");
    }
  }
  return a;
}

// Enters the network namespace of pid (and first its user namespace, when it has another one:
// an unprivileged tools/isolate makes one, and only its owner may then enter the net namespace).
void join_namespace(int pid) {
  const std::string base = "/proc/" + std::to_string(pid) + "/ns/";
  auto same = [&](const char* ns) {
    char a[64] = {}, b[64] = {};
    ssize_t na = ::readlink((base + ns).c_str(), a, sizeof a - 1), nb = ::readlink((std::string("/proc/self/ns/") + ns).c_str(), b, sizeof b - 1);
    if (na < 0) throw Fail(1, "--join " + std::to_string(pid) + ": no such process, or its namespaces cannot be read (" + std::strerror(errno) + ")");
    return nb > 0 && std::string(a, na) == std::string(b, nb);
  };
  auto enter = [&](const char* ns, int type) {
    int fd = ::open((base + ns).c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0 || ::setns(fd, type) != 0) {
      std::string why = std::strerror(errno);
      if (fd >= 0) ::close(fd);
      throw Fail(1, "--join " + std::to_string(pid) + ": cannot enter its " + ns + " namespace (" + why + ")");
    }
    ::close(fd);
  };
  if (!same("user")) enter("user", CLONE_NEWUSER);
  if (!same("net")) enter("net", CLONE_NEWNET);
}

struct Client {
  std::map<uint32_t, uint32_t> subscriptions;  // subscription id -> channel id
};

class View {
 public:
  View(const Args& a, std::vector<detour::sim::Obstacle> obstacles)
      : args_(a),
        conv_(options(a), std::move(obstacles)),
        server_({[this](int c) { open(c); }, [this](int c) { clients_.erase(c); },
                 [this](int c, const std::string& t) { message(c, t); }},
                kSubprotocol) {}

  void listen() {
    try {
      server_.listen("127.0.0.1", args_.port);
    } catch (const std::exception& e) {
      throw Fail(1, "127.0.0.1:" + std::to_string(args_.port) + " is taken or unusable (" + e.what() +
                        "): another tools/view or another program listens there; use --port N");
    }
    for (const detour::mcap::Topic* t : conv_.foxglove_topics()) channel_id(t);
  }

  void open_bus(const detour::TransportFactory& open_transport) {
    bus_ = std::make_unique<detour::Bus>(open_transport(args_.lcm_url));
    bus_->subscribe_raw(".*", [this](const detour::RawMessage* rb, const std::string& ch) {
      if (!args_.depth && ch == detour::channel::kDepthImage) return;
      out_.clear();
      if (!conv_.convert(ch, static_cast<const uint8_t*>(rb->data), static_cast<int>(rb->data_size), out_)) return;
      for (const auto& c : out_) forward(c);
    });
  }

  int run() {
    const auto start = std::chrono::steady_clock::now();
    while (!g_stop) {
      server_.poll();
      bus_->handle(5);
      if (args_.duration_s > 0 && std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() >= args_.duration_s)
        break;
    }
    server_.close_all("detour-view stopping");
    for (int i = 0; i < 40 && server_.clients() > 0; ++i) server_.poll(), ::usleep(5000);
    std::cerr << "detour-view: stopped; sent " << sent_ << " messages, " << throttled_ << " throttled" << std::endl;
    return 0;
  }

 private:
  static detour::mcap::ConvertOptions options(const Args& a) {
    detour::mcap::ConvertOptions o;
    o.depth_images = a.depth;
    return o;
  }
  struct Channel {
    uint32_t id;
    const detour::mcap::Topic* topic;
    std::chrono::steady_clock::time_point last{};
  };

  json advertisement(const Channel& c) const {
    return {{"id", c.id}, {"topic", c.topic->name}, {"encoding", "json"}, {"schemaName", c.topic->schema_name},
            {"schema", std::string(c.topic->schema)}, {"schemaEncoding", "jsonschema"}};
  }

  Channel& channel_id(const detour::mcap::Topic* t) {
    auto it = channels_.find(t);
    if (it != channels_.end()) return it->second;
    Channel& c = channels_[t] = Channel{static_cast<uint32_t>(channels_.size() + 1), t};
    by_id_[c.id] = &c;
    std::string adv = json{{"op", "advertise"}, {"channels", json::array({advertisement(c)})}}.dump();
    for (auto& [h, cl] : clients_) send_text(h, adv);
    return c;
  }

  void open(int h) {
    clients_[h];
    send_text(h, json{{"op", "serverInfo"}, {"name", "detour-view"}, {"capabilities", json::array()},
                      {"supportedEncodings", json::array()}, {"metadata", json::object()},
                      {"sessionId", std::to_string(::getpid())}}
                     .dump());
    json all = json::array();
    for (const auto& [t, c] : channels_) all.push_back(advertisement(c));
    send_text(h, json{{"op", "advertise"}, {"channels", all}}.dump());
  }

  void message(int h, const std::string& text) {
    auto cl = clients_.find(h);
    if (cl == clients_.end()) return;
    json m = json::parse(text, nullptr, false);
    if (m.is_discarded() || !m.is_object() || !m.contains("op")) return status(h, 2, "not a JSON object with an op");
    const std::string op = m.value("op", "");
    if (op == "subscribe" && m.contains("subscriptions") && m["subscriptions"].is_array()) {
      for (const auto& s : m["subscriptions"]) {
        if (!s.is_object() || !s.contains("id") || !s.contains("channelId") || !s["id"].is_number_unsigned() ||
            !s["channelId"].is_number_unsigned())
          return status(h, 2, "subscribe: each subscription needs an id and a channelId");
        uint32_t ch = s["channelId"].get<uint32_t>();
        if (!by_id_.count(ch)) {
          status(h, 1, "subscribe: unknown channel " + std::to_string(ch));
          continue;
        }
        cl->second.subscriptions[s["id"].get<uint32_t>()] = ch;
      }
    } else if (op == "unsubscribe" && m.contains("subscriptionIds") && m["subscriptionIds"].is_array()) {
      for (const auto& id : m["subscriptionIds"])
        if (id.is_number_unsigned()) cl->second.subscriptions.erase(id.get<uint32_t>());
    } else {
      status(h, 1, "unsupported operation '" + op + "'");
    }
  }

  void status(int h, int level, const std::string& message) {
    send_text(h, json{{"op", "status"}, {"level", level}, {"message", message}}.dump());
  }

  void send_text(int h, const std::string& s) { server_.send(h, s, false); }

  void forward(const detour::mcap::Converted& c) {
    Channel& ch = channel_id(c.topic);
    const auto now = std::chrono::steady_clock::now();
    const bool always = c.topic->name == detour::mcap::kTopicLog || c.topic->name == detour::mcap::kTopicObstacles;
    if (!always && args_.rate_hz > 0 && ch.last.time_since_epoch().count() != 0 &&
        std::chrono::duration<double>(now - ch.last).count() < 1.0 / args_.rate_hz) {
      ++throttled_;
      return;
    }
    ch.last = now;
    const uint64_t t = c.utime > 0 ? static_cast<uint64_t>(c.utime) * 1000 : 0;
    for (auto& [h, cl] : clients_) {
      for (const auto& [sub, id] : cl.subscriptions) {
        if (id != ch.id) continue;
        std::string frame(1 + 4 + 8, '\0');
        frame[0] = 0x01;  // MessageData
        for (int i = 0; i < 4; ++i) frame[1 + i] = static_cast<char>((sub >> (8 * i)) & 0xFF);
        for (int i = 0; i < 8; ++i) frame[5 + i] = static_cast<char>((t >> (8 * i)) & 0xFF);
        frame += c.json;
        if (server_.send(h, frame, true)) ++sent_;  // a slow client loses messages, not memory
        else ++throttled_;
      }
    }
  }

  Args args_;
  detour::mcap::Converter conv_;
  detour::view::WsServer server_;
  std::unique_ptr<detour::Bus> bus_;
  std::map<int, Client> clients_;
  std::map<const detour::mcap::Topic*, Channel> channels_;
  std::map<uint32_t, Channel*> by_id_;
  std::vector<detour::mcap::Converted> out_;
  int64_t sent_ = 0, throttled_ = 0;
};

}  // namespace

int detour::supervisor::view_main(int argc, char** argv, const TransportFactory& open_transport) {
  try {
    Args a = parse(argc, argv);
    std::vector<detour::sim::Obstacle> obstacles;
    if (!a.scenario.empty()) obstacles = detour::mcap::scenario_obstacles(a.scenario);
    View view(a, std::move(obstacles));
    view.listen();  // in the namespace we were started in: the user's loopback
    if (a.join) join_namespace(a.join);
    try {
      view.open_bus(open_transport);
    } catch (const std::exception& e) {
      throw Fail(1, std::string("cannot open the bus: ") + e.what());
    }
    std::signal(SIGINT, [](int) { g_stop = 1; });
    std::signal(SIGTERM, [](int) { g_stop = 1; });
    std::cerr << "detour-view: Foxglove WebSocket on ws://127.0.0.1:" << a.port << " bridging "
              << (a.join ? "the bus of process " + std::to_string(a.join) : std::string("this namespace's bus"))
              << " (" << (a.rate_hz > 0 ? "at most " + shortest(a.rate_hz) + " Hz per topic" : std::string("unthrottled"))
              << (a.depth ? ", depth frames on" : ", depth frames off") << ")" << std::endl;
    return view.run();
  } catch (const Fail& f) {
    std::cerr << "detour-view: " << f.what() << (f.code == 2 ? "\n" + std::string(kUsage) : "") << std::endl;
    return f.code;
  } catch (const std::exception& e) {
    std::cerr << "detour-view: " << e.what() << std::endl;
    return 1;
  }
}
