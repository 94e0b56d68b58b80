// Writes the synthetic run described in synthetic_run.hpp as an LCM log.
#include "supervisor/synthetic_run.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

#include <detour/registry.hpp>

#include "components/core/demand.hpp"
#include "lcmtypes/record_stream.hpp"

namespace detour::supervisor::testing {
namespace {

struct Segment {
  double t0, t1;
  Eigen::Vector3d p0, p1;
  int8_t mode;
};
const Segment kSegments[] = {
    {0.0, 1.0, {0, 0, 0}, {0, 0, 5}, master_status_t::MODE_IDLE},
    {1.0, 3.5, {0, 0, 5}, {10, 0, 5}, master_status_t::MODE_MISSION},
    {3.5, 6.0, {10, 0, 5}, {14, 3, 5}, master_status_t::MODE_AVOIDING},
    {6.0, 10.0, {14, 3, 5}, {26, 3, 5}, master_status_t::MODE_AVOIDING},
    {10.0, 12.5, {26, 3, 5}, {30, 0, 5}, master_status_t::MODE_RETURNING},
    {12.5, 17.5, {30, 0, 5}, {50, 0, 5}, master_status_t::MODE_MISSION},
    {17.5, 18.5, {50, 0, 5}, {50, 0, 0}, master_status_t::MODE_DONE},
};
constexpr double kEnd = 18.5;  // 185 frames/statuses at 10 Hz, 1851 states at 100 Hz

// The segment in force at t ([t0, t1), the last one closed).
const Segment& segment_at(double t) {
  for (const auto& s : kSegments)
    if (t < s.t1) return s;
  return kSegments[std::size(kSegments) - 1];
}
Eigen::Vector3d position_at(double t) {
  const Segment& s = segment_at(t);
  return s.p0 + (s.p1 - s.p0) * ((std::min(t, s.t1) - s.t0) / (s.t1 - s.t0));
}
Eigen::Vector3d velocity_at(double t) {
  const Segment& s = segment_at(t);
  return (s.p1 - s.p0) / (s.t1 - s.t0);
}
int64_t us(double t) { return std::llround(t * 1e6); }
void put(double* dst, const Eigen::Vector3d& v) { dst[0] = v.x(), dst[1] = v.y(), dst[2] = v.z(); }
std::vector<double> vec(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

struct Event {
  int64_t utime;
  std::string channel;
  std::vector<uint8_t> data;
};

class Recorder {
 public:
  // A message on a channel of the registry that carries its type.
  template <class T>
  void add(const std::string& channel, const T& msg) {
    DETOUR_DEMAND(registry::carries<T>(channel));
    events_.push_back({msg.utime, channel, encode_message(msg)});
  }
  void add_raw(int64_t utime, const std::string& channel, std::vector<uint8_t> data) {
    events_.push_back({utime, channel, std::move(data)});
  }
  void write(const std::string& path) {
    std::stable_sort(events_.begin(), events_.end(), [](const Event& a, const Event& b) { return a.utime < b.utime; });
    record::LogWriter log(path);
    // The timestamp is the wall clock: never used by the metrics.
    for (auto& e : events_) log.write(e.channel, 1'700'000'000'000'000 + e.utime, e.data);
  }

 private:
  std::vector<Event> events_;
};

void add_depth_frames(Recorder& rec) {
  // Camera at the vehicle, looking along +x: camera x right = −y, y down = −z, z forward = +x.
  Eigen::Matrix3d r;
  r.col(0) = Eigen::Vector3d(0, -1, 0);
  r.col(1) = Eigen::Vector3d(0, 0, -1);
  r.col(2) = Eigen::Vector3d(1, 0, 0);
  Eigen::Quaterniond q(r);
  for (int k = 0; k <= 185; ++k) {
    double t = k / 10.0;
    depth_image_t m{};
    m.utime = us(t);
    m.frame_index = k;
    m.width = 424;
    m.height = 240;
    m.fx = 212 / std::tan(43.5 * M_PI / 180);
    m.fy = 120 / std::tan(29.0 * M_PI / 180);
    m.cx = 212;
    m.cy = 120;
    m.min_range = 0.2;
    m.max_range = 10.0;
    m.encoding = depth_image_t::ENCODING_UINT16_MM;
    put(m.sensor_position, position_at(t));
    m.sensor_orientation[0] = q.w(), m.sensor_orientation[1] = q.x();
    m.sensor_orientation[2] = q.y(), m.sensor_orientation[3] = q.z();
    m.data_size = 16;  // the pixels are not analysed
    m.data.assign(16, 0);
    rec.add(channel::kDepthImage, m);
  }
}

void add_master_side(Recorder& rec) {
  for (int k = 0; k <= 185; ++k) {
    double t = k / 10.0;
    master_status_t m{};
    m.utime = us(t);
    m.mode = segment_at(t).mode;
    m.reason = "synthetic";
    rec.add(channel::kMasterStatus, m);
  }
  mission_t mission{};
  mission.utime = us(0.5);
  mission.num_waypoints = 2;
  mission.waypoints = {{0, 0, 5}, {50, 0, 5}};
  mission.cruise_speed = 4.0;
  mission.num_photos = 6;
  for (int i = 0; i < 6; ++i) mission.photo_positions.push_back({10.0 * i, 0, 5});
  rec.add(channel::kMission, mission);

  int plan = 0;
  auto add_path = [&](double t) {
    path_t p{};
    p.utime = us(t);
    p.request_id = 1;
    p.plan_id = ++plan;
    p.points = {vec(position_at(t)), {14, 3, 5}, {26, 3, 5}, {30, 0, 5}};
    p.num_points = static_cast<int32_t>(p.points.size());
    p.planning_time_us = 1000LL * plan;  // 1 … 33 ms
    p.status = path_t::STATUS_EXACT;
    rec.add(channel::kSafePath, p);
  };
  for (int k = 0; k < 32; ++k) add_path(3.6 + 0.2 * k);
  add_path(10.5);
  {  // a failed plan while RETURNING: published, but no path found
    path_t p{};
    p.utime = us(11.0);
    p.request_id = 1;
    p.plan_id = ++plan;
    p.planning_time_us = 17000;
    p.status = path_t::STATUS_NO_SOLUTION;
    rec.add(channel::kSafePath, p);
  }

  // Setpoints: a carrot 0.1 s ahead on the flown trajectory, 20 Hz, off the 50 ms grid.
  for (int k = 0; 0.025 + 0.05 * k <= kEnd; ++k) {
    double t = 0.025 + 0.05 * k;
    setpoint_t s{};
    s.utime = us(t);
    put(s.position, position_at(t + 0.1));
    s.max_speed = 4.0;
    rec.add(channel::kSetpoint, s);
  }

  struct Trigger { double t; int index; bool reflown; Eigen::Vector3d offset; };
  for (const Trigger& tr : {Trigger{1.0, 0, false, {0, 0, 0}}, Trigger{3.5, 1, false, {0, 0, 0}},
                            Trigger{12.5, 3, true, {0, 0, 0}}, Trigger{15.0, 4, false, {0.2, 0, 0}},
                            Trigger{17.5, 5, false, {0, 0, 0}}}) {
    camera_trigger_t c{};
    c.utime = us(tr.t);
    c.index = tr.index;
    put(c.planned, Eigen::Vector3d(10.0 * tr.index, 0, 5));
    put(c.actual, position_at(tr.t) + tr.offset);
    c.reflown = tr.reflown;
    rec.add(channel::kCameraTrigger, c);
  }
  for (auto [t, ev] : {std::pair{1.0, run_event_t::EVENT_START_MISSION}, {17.5, run_event_t::EVENT_COMPLETED}}) {
    run_event_t e{};
    e.utime = us(t);
    e.event = ev;
    e.component = "supervisor";
    rec.add(channel::kRunEvent, e);
  }

  for (int i = 0; i < 2; ++i) {
    occupancy_grid_t g{};
    g.utime = us(4.0 + i);
    g.origin_x = 10;
    g.origin_y = -12.5;
    g.resolution = 0.5;
    g.width = g.height = 50;
    g.num_cells = 2500;
    g.values.assign(2500, 0);
    for (int iy = 0; iy < 50; ++iy)
      for (int ix = 0; ix < 50; ++ix) {
        double x = 10 + (ix + 0.5) * 0.5, y = -12.5 + (iy + 0.5) * 0.5;
        double dx = std::max(std::abs(x - 20) - 1, 0.0), dy = std::max(std::abs(y) - 0.5, 0.0);
        double d = std::max(dx, dy);
        g.values[iy * 50 + ix] = d == 0 ? 100 : d < 2.5 ? 80 : d < 3.0 ? 30 : 0;
      }
    g.d_safe = 3;
    put(g.target, Eigen::Vector3d(30, 0, 5));
    rec.add(channel::kLocalMap, g);
  }
}

}  // namespace

sim::WorldSpec synthetic_world() {
  sim::WorldSpec spec;
  spec.name = "synthetic";
  sim::ObstacleSpec box;
  box.type = "box";
  box.name = "box 20/0";
  box.center = {20, 0};
  box.size = {2, 1, 25};
  spec.obstacles.push_back(box);
  return spec;
}

void write_synthetic_log(const std::string& path, const SyntheticOptions& o) {
  Recorder rec;
  for (int k = 0; k <= 1850; ++k) {
    double t = k / 100.0;
    vehicle_state_t s{};
    s.utime = us(t);
    put(s.position, position_at(t));
    put(s.velocity, velocity_at(t));
    s.orientation[0] = 1;
    rec.add(channel::kVehicleState, s);
    if (k % 2 == 0) {
      sim_status_t st{};
      st.utime = s.utime;
      st.ready = true;
      st.real_time_factor = 1;
      if (o.collide && t >= 8.0) {
        st.collided = true;
        st.collision_utime = us(8.0);
        put(st.collision_point, Eigen::Vector3d(20, 0.5, 5));
        st.collision_object = "box 20/0";
      }
      rec.add(channel::kSimStatus, st);
    }
  }
  add_depth_frames(rec);
  if (o.master) add_master_side(rec);
  // Heartbeats every second; the last counters count.
  for (int k = 0; k <= 18; ++k) {
    for (auto [name, cpu_final] : {std::pair{"sim", 3.5}, {"planner", 12.25}}) {
      heartbeat_t h{};
      h.utime = us(k);
      h.component = name;
      h.state = heartbeat_t::STATE_READY;
      h.counter_names = {"messages", "cpu_s", "max_rss_kb"};
      // The planner's peak RSS grows to 64 MiB by k = 9 and stays (ru_maxrss never falls).
      h.counter_values = {double(k), cpu_final * k / 18.0, 1024.0 * (name == std::string("planner") ? 32.0 + 32.0 * std::min(k, 9) / 9 : 20.0)};
      h.num_counters = 3;
      rec.add(channel::kHeartbeat, h);
    }
  }
  if (o.garbage) {
    rec.add_raw(us(5.005), channel::kVehicleState, std::vector<uint8_t>(40, 0xAB));
    rec.add_raw(us(5.0), "SOMETHING_ELSE", std::vector<uint8_t>(8, 1));
  }
  rec.write(path);
}

}  // namespace detour::supervisor::testing
