// A minimal detour component for the runtime tests: echoes PROBE_IN (run_event_t) and PROBE_BIG
// (depth_image_t) back on *_OUT, publishes a sim-time tick count, and otherwise behaves like every
// process (heartbeat, config, clean stop on SIGTERM).
#include <detour/depth_image_t.hpp>
#include <detour/run_event_t.hpp>

#include "components/runtime.hpp"

namespace {
struct ProbeOptions {
  double tick_hz = 10.0;  // sim-time timer rate
  template <class V>
  void visit(V& v) {
    v.param("tick_hz", tick_hz, 0.1, 1000.0, "Hz", "sim-time timer rate");
  }
};
}  // namespace

int main(int argc, char** argv) {
  return detour::component_main(argc, argv, "bus-probe", "Echoes test messages.", [](detour::Component& c) {
    auto opts = detour::config::load<ProbeOptions>(c.config(), "probe");
    auto ticks = std::make_shared<int>(0);
    c.bus().subscribe<detour::run_event_t>(
        "PROBE_IN", std::function<void(const detour::run_event_t&)>([&c](const detour::run_event_t& m) {
          detour::run_event_t out = m;
          out.detail = "echo:" + m.detail;
          c.bus().publish("PROBE_OUT", out);
        }));
    c.bus().subscribe<detour::depth_image_t>(
        "PROBE_BIG", std::function<void(const detour::depth_image_t&)>([&c](const detour::depth_image_t& m) {
          detour::depth_image_t out = m;
          c.bus().publish("PROBE_BIG_OUT", out);
        }));
    c.loop().every(1.0 / opts.tick_hz, [&c, ticks] {
      ++*ticks;
      c.set_counter("ticks", *ticks);
    });
    c.set_state(detour::Component::State::kReady);
  });
}
