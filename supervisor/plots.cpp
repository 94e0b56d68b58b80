// The run plots: one TopView canvas (world metres → pixels, equal scales, grid, axes, legend)
// shared by the trajectory, speed and sweep figures.
#include "supervisor/plots.hpp"

#include <Eigen/Geometry>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <stdexcept>

namespace detour::supervisor {
namespace {

const cv::Scalar kWhite(255, 255, 255), kBlack(0, 0, 0), kGridColor(225, 225, 225), kAxisColor(90, 90, 90);
const cv::Scalar kObstacleColor(70, 70, 70), kPathColor(235, 170, 90), kTrajectoryColor(160, 60, 20);
const cv::Scalar kMissionColor(150, 150, 150), kStartColor(40, 170, 40), kGoalColor(30, 30, 220), kPhotoColor(0, 140, 255);
constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;
constexpr int kLeft = 90, kRight = 300, kTop = 60, kBottom = 70;  // margins [px]

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

// Hershey fonts are ASCII only: spell out the few non-ASCII characters titles use, drop others.
std::string ascii(const std::string& s) {
  static const std::pair<const char*, const char*> kSpelled[] = {{"—", "-"}, {"–", "-"}, {"±", "+/-"},
                                                                 {"→", "->"}, {"×", "x"}, {"°", " deg"}};
  std::string out;
  for (std::size_t i = 0; i < s.size();) {
    if (static_cast<unsigned char>(s[i]) < 0x80) {
      out += s[i++];
      continue;
    }
    bool done = false;
    for (auto [from, to] : kSpelled)
      if (s.compare(i, std::strlen(from), from) == 0) {
        out += to, i += std::strlen(from), done = true;
        break;
      }
    if (!done)
      do ++i;
      while (i < s.size() && (static_cast<unsigned char>(s[i]) & 0xC0) == 0x80);
  }
  return out;
}

void text(cv::Mat& img, const std::string& s, cv::Point at, double scale, int thickness = 1) {
  cv::putText(img, ascii(s), at, kFont, scale, kBlack, thickness, cv::LINE_AA);
}

struct LegendEntry {
  std::string label;
  cv::Scalar color;
  enum Kind { kLine, kThinLine, kFill, kDot, kRing, kCross } kind;
};

// World x-y (metres, y up) to image pixels (y down), fitted into the plot area.
class TopView {
 public:
  explicit TopView(Eigen::AlignedBox2d box) : img_(kPlotHeightPx, kPlotWidthPx, CV_8UC3, kWhite) {
    area_ = cv::Rect(kLeft, kTop, kPlotWidthPx - kLeft - kRight, kPlotHeightPx - kTop - kBottom);
    Eigen::Vector2d size = box.sizes().cwiseMax(1.0);
    scale_ = std::min(area_.width / size.x(), area_.height / size.y());
    center_ = box.center();
  }

  cv::Mat& img() { return img_; }
  const cv::Rect& area() const { return area_; }
  cv::Point px(double x, double y) const {
    return {static_cast<int>(std::lround(area_.x + area_.width / 2.0 + (x - center_.x()) * scale_)),
            static_cast<int>(std::lround(area_.y + area_.height / 2.0 - (y - center_.y()) * scale_))};
  }
  cv::Point px(const Eigen::Vector3d& p) const { return px(p.x(), p.y()); }
  double x_at(int u) const { return center_.x() + (u - area_.x - area_.width / 2.0) / scale_; }
  double y_at(int v) const { return center_.y() - (v - area_.y - area_.height / 2.0) / scale_; }

  void grid() {
    // About ten lines across the larger extent, at 1-2-5 steps.
    double extent = std::max(area_.width, area_.height) / scale_;
    for (double s : {1.0, 2.0, 5.0, 10.0, 20.0, 50.0, 100.0, 200.0, 500.0, 1000.0}) {
      step_ = s;
      if (extent / s <= 14) break;
    }
    const double step = step_;
    for (double x = std::ceil(x_at(area_.x) / step) * step; x <= x_at(area_.br().x); x += step)
      cv::line(img_, {px(x, 0).x, area_.y}, {px(x, 0).x, area_.br().y}, kGridColor, 1);
    for (double y = std::ceil(y_at(area_.br().y) / step) * step; y <= y_at(area_.y); y += step)
      cv::line(img_, {area_.x, px(0, y).y}, {area_.br().x, px(0, y).y}, kGridColor, 1);
  }

  void obstacles(const sim::World& world) {
    for (const auto& o : world.obstacles()) {
      cv::Point c = px(o.center.x(), o.center.y());
      if (o.shape == sim::Obstacle::Shape::kBox) {
        Eigen::Matrix3d r = o.rotation();
        std::vector<cv::Point> poly;
        for (auto [sx, sy] : {std::pair{-1, -1}, {1, -1}, {1, 1}, {-1, 1}}) {
          Eigen::Vector3d corner = o.center + r * Eigen::Vector3d(sx * o.half_extents.x(), sy * o.half_extents.y(), 0);
          poly.push_back(px(corner));
        }
        cv::fillPoly(img_, std::vector<std::vector<cv::Point>>{poly}, kObstacleColor, cv::LINE_AA);
      } else {
        cv::circle(img_, c, std::max(1, static_cast<int>(std::lround(o.half_extents.x() * scale_))), kObstacleColor,
                   cv::FILLED, cv::LINE_AA);
      }
    }
  }

  // Obstacle-bearing cells of the local maps, blended at `alpha` (newer maps drawn over older).
  void local_maps(const std::vector<Grid2D>& maps, double alpha) {
    cv::Mat layer = img_.clone();
    for (const auto& g : maps) {
      for (int iy = 0; iy < g.height; ++iy) {
        for (int ix = 0; ix < g.width; ++ix) {
          int8_t v = g.at(ix, iy);
          cv::Scalar color;
          if (v >= cell::kOccupied) color = cv::Scalar(60, 60, 200);
          else if (v >= cell::kSafety) color = cv::Scalar(80, 150, 250);
          else if (v >= cell::kOuterRim) color = cv::Scalar(150, 230, 250);
          else if (v == cell::kUnknown) color = cv::Scalar(215, 215, 215);
          else continue;
          double x0 = g.origin_x + ix * g.resolution, y0 = g.origin_y + iy * g.resolution;
          cv::rectangle(layer, px(x0, y0), px(x0 + g.resolution, y0 + g.resolution), color, cv::FILLED);
        }
      }
    }
    cv::addWeighted(layer, alpha, img_, 1.0 - alpha, 0.0, img_);
  }

  void polyline(const Trajectory& pts, const cv::Scalar& color, int thickness) {
    std::vector<cv::Point> p;
    for (const auto& q : pts) p.push_back(px(q));
    if (p.size() >= 2) cv::polylines(img_, p, false, color, thickness, cv::LINE_AA);
  }

  void marker(const Eigen::Vector3d& p, const cv::Scalar& color, LegendEntry::Kind kind, int size = 8) {
    cv::Point c = px(p);
    if (kind == LegendEntry::kCross) {
      cv::line(img_, c - cv::Point(size, size), c + cv::Point(size, size), color, 3, cv::LINE_AA);
      cv::line(img_, c - cv::Point(size, -size), c + cv::Point(size, -size), color, 3, cv::LINE_AA);
    } else {
      cv::circle(img_, c, size, color, kind == LegendEntry::kRing ? 2 : cv::FILLED, cv::LINE_AA);
    }
  }

  // Margins, axes with metre ticks, title and legend; call after the scene is drawn.
  void frame(const std::string& title, const std::vector<LegendEntry>& legend) {
    cv::Mat mask(img_.size(), CV_8UC1, cv::Scalar(255));
    mask(area_).setTo(0);
    img_.setTo(kWhite, mask);
    cv::rectangle(img_, area_, kAxisColor, 1);
    for (double x = std::ceil(x_at(area_.x) / step_) * step_; x <= x_at(area_.br().x); x += step_) {
      std::string t = fmt("%g", x == 0 ? 0.0 : x);
      text(img_, t, {px(x, 0).x - 6 * static_cast<int>(t.size()), area_.br().y + 22}, 0.5);
    }
    for (double y = std::ceil(y_at(area_.br().y) / step_) * step_; y <= y_at(area_.y); y += step_) {
      std::string t = fmt("%g", y == 0 ? 0.0 : y);
      text(img_, t, {area_.x - 12 - 10 * static_cast<int>(t.size()), px(0, y).y + 5}, 0.5);
    }
    text(img_, "x [m]", {area_.x + area_.width / 2 - 25, area_.br().y + 52}, 0.7);
    text(img_, "y [m]", {12, area_.y - 12}, 0.7);
    text(img_, title, {area_.x, 38}, 0.9, 2);
    int y = area_.y + 20;
    const int x = area_.br().x + 20;
    for (const auto& e : legend) {
      cv::Point a(x, y), b(x + 30, y);
      switch (e.kind) {
        case LegendEntry::kLine: cv::line(img_, a, b, e.color, 3, cv::LINE_AA); break;
        case LegendEntry::kThinLine: cv::line(img_, a, b, e.color, 1, cv::LINE_AA); break;
        case LegendEntry::kFill: cv::rectangle(img_, a - cv::Point(0, 7), b + cv::Point(0, 7), e.color, cv::FILLED); break;
        case LegendEntry::kDot: cv::circle(img_, a + cv::Point(15, 0), 6, e.color, cv::FILLED, cv::LINE_AA); break;
        case LegendEntry::kRing: cv::circle(img_, a + cv::Point(15, 0), 6, e.color, 2, cv::LINE_AA); break;
        case LegendEntry::kCross:
          cv::line(img_, a + cv::Point(9, -6), a + cv::Point(21, 6), e.color, 3, cv::LINE_AA);
          cv::line(img_, a + cv::Point(9, 6), a + cv::Point(21, -6), e.color, 3, cv::LINE_AA);
          break;
      }
      text(img_, e.label, {x + 40, y + 5}, 0.5);
      y += 28;
    }
  }

  void save(const std::string& path) const {
    bool ok = false;
    try {
      ok = cv::imwrite(path, img_);
    } catch (const cv::Exception&) {
    }
    if (!ok) throw std::runtime_error("cannot write plot '" + path + "'");
  }

 private:
  cv::Mat img_;
  cv::Rect area_;
  double scale_ = 1;
  double step_ = 10;
  Eigen::Vector2d center_;
};

// The scene's extent: obstacle footprints and every point drawn, with a margin.
Eigen::AlignedBox2d scene_box(const sim::World& world, const std::vector<const Trajectory*>& sets) {
  Eigen::AlignedBox2d box;
  for (const auto& o : world.obstacles()) {
    Eigen::AlignedBox3d b = o.aabb();
    box.extend(b.min().head<2>()).extend(b.max().head<2>());
  }
  for (const Trajectory* t : sets)
    for (const auto& p : *t) box.extend(Eigen::Vector2d(p.head<2>()));
  if (box.isEmpty()) box.extend(Eigen::Vector2d(0, 0));
  return Eigen::AlignedBox2d(box.min().array() - 3.0, box.max().array() + 3.0);
}

// Start, goal, planned photo positions and the collision point, plus their legend entries.
void mission_marks(TopView& view, const RunTrace& tr, std::vector<LegendEntry>& legend) {
  for (const auto& p : tr.photo_positions) view.marker(p, kPhotoColor, LegendEntry::kRing, 9);
  for (const auto& p : tr.photos_taken) view.marker(p, kPhotoColor, LegendEntry::kDot, 5);
  if (!tr.photo_positions.empty()) legend.push_back({"photo planned", kPhotoColor, LegendEntry::kRing});
  if (!tr.photos_taken.empty()) legend.push_back({"photo taken", kPhotoColor, LegendEntry::kDot});
  Trajectory pos = tr.mission_positions();
  if (!pos.empty()) {
    view.marker(pos.front(), kStartColor, LegendEntry::kDot, 8);
    legend.push_back({"start", kStartColor, LegendEntry::kDot});
  }
  if (!tr.mission_waypoints.empty()) {
    view.marker(tr.mission_waypoints.back(), kGoalColor, LegendEntry::kRing, 10);
    legend.push_back({"goal", kGoalColor, LegendEntry::kRing});
  }
  if (tr.collision_point) {
    view.marker(*tr.collision_point, cv::Scalar(0, 0, 255), LegendEntry::kCross, 10);
    legend.push_back({"collision", cv::Scalar(0, 0, 255), LegendEntry::kCross});
  }
}

// The planner republishes continuously (hundreds of paths a second): draw the last path of each
// request and an even sample of the rest, so the figure shows the paths rather than a smear.
std::vector<const PlannedPath*> paths_to_draw(const std::vector<PlannedPath>& paths) {
  constexpr std::size_t kSample = 40;
  std::vector<const PlannedPath*> out;
  const std::size_t stride = std::max<std::size_t>(1, paths.size() / kSample);
  for (std::size_t i = 0; i < paths.size(); ++i) {
    bool last_of_request = i + 1 == paths.size() || paths[i + 1].request_id != paths[i].request_id;
    if (last_of_request || i % stride == 0) out.push_back(&paths[i]);
  }
  return out;
}

std::vector<const Trajectory*> trace_sets(const RunTrace& tr, const Trajectory& pos, std::vector<Trajectory>& keep) {
  keep.clear();
  for (const auto& p : tr.paths) keep.push_back(p.points);
  keep.push_back(tr.mission_waypoints);
  std::vector<const Trajectory*> sets{&pos};
  for (const auto& k : keep) sets.push_back(&k);
  return sets;
}

}  // namespace

void plot_trajectory(const RunTrace& tr, const sim::World& world, const std::string& png_path,
                     const std::string& title) {
  Trajectory pos = tr.mission_positions();
  std::vector<Trajectory> keep;
  TopView view(scene_box(world, trace_sets(tr, pos, keep)));
  std::vector<LegendEntry> legend;
  view.grid();
  view.local_maps(tr.local_maps, 0.45);
  if (!tr.local_maps.empty()) legend.push_back({"local map (inflated)", cv::Scalar(80, 150, 250), LegendEntry::kFill});
  view.obstacles(world);
  legend.push_back({"obstacle (true)", kObstacleColor, LegendEntry::kFill});
  view.polyline(tr.mission_waypoints, kMissionColor, 1);
  if (tr.mission_waypoints.size() >= 2) legend.push_back({"mission line", kMissionColor, LegendEntry::kThinLine});
  std::vector<const PlannedPath*> shown = paths_to_draw(tr.paths);
  for (const PlannedPath* p : shown) view.polyline(p->points, kPathColor, 1);
  if (!tr.paths.empty())
    legend.push_back({"RRT* paths (" + std::to_string(shown.size()) + "/" + std::to_string(tr.paths.size()) + ")",
                      kPathColor, LegendEntry::kThinLine});
  view.polyline(pos, kTrajectoryColor, 3);
  legend.push_back({"trajectory", kTrajectoryColor, LegendEntry::kLine});
  mission_marks(view, tr, legend);
  view.frame(title, legend);
  view.save(png_path);
}

void plot_speed(const RunTrace& tr, const sim::World& world, const std::string& png_path, const std::string& title) {
  std::vector<const TrajectorySample*> samples;
  double v_top = 1.0;
  for (const auto& s : tr.samples) {
    if (s.utime < tr.mission_start_utime || s.utime > tr.mission_end_utime) continue;
    samples.push_back(&s);
    v_top = std::max(v_top, s.speed_xy());
  }
  v_top = std::ceil(v_top);
  Trajectory pos = tr.mission_positions();
  std::vector<Trajectory> keep;
  TopView view(scene_box(world, trace_sets(tr, pos, keep)));
  view.grid();
  view.obstacles(world);
  cv::Mat ramp(1, 256, CV_8UC1), lut;
  for (int i = 0; i < 256; ++i) ramp.at<uint8_t>(i) = static_cast<uint8_t>(i);
  cv::applyColorMap(ramp, lut, cv::COLORMAP_TURBO);
  auto color_of = [&](double v) {
    int i = std::clamp(static_cast<int>(v / v_top * 255.0), 0, 255);
    cv::Vec3b c = lut.at<cv::Vec3b>(i);
    return cv::Scalar(c[0], c[1], c[2]);
  };
  for (std::size_t i = 1; i < samples.size(); ++i)
    cv::line(view.img(), view.px(samples[i - 1]->position), view.px(samples[i]->position),
             color_of(0.5 * (samples[i - 1]->speed_xy() + samples[i]->speed_xy())), 4, cv::LINE_AA);
  std::vector<LegendEntry> legend{{"obstacle (true)", kObstacleColor, LegendEntry::kFill}};
  mission_marks(view, tr, legend);
  view.frame(title, legend);
  // Colour bar under the legend: speed from 0 (bottom) to v_top.
  const cv::Rect& a = view.area();
  cv::Rect bar(a.br().x + 30, a.y + 220, 28, a.height - 260);
  for (int y = 0; y < bar.height; ++y)
    cv::line(view.img(), {bar.x, bar.br().y - y}, {bar.br().x, bar.br().y - y},
             color_of(v_top * y / std::max(1, bar.height - 1)), 1);
  cv::rectangle(view.img(), bar, kAxisColor, 1);
  const double tick = v_top <= 3 ? 0.5 : v_top <= 8 ? 1.0 : 2.0;  // v_top is a whole number
  for (double v = 0; v <= v_top + 1e-9; v += tick) {
    int y = bar.br().y - static_cast<int>(std::lround((bar.height - 1) * v / v_top));
    cv::line(view.img(), {bar.br().x, y}, {bar.br().x + 6, y}, kBlack, 1);
    text(view.img(), fmt("%g", v), {bar.br().x + 10, y + 5}, 0.5);
  }
  text(view.img(), "speed [m/s]", {bar.x - 10, bar.y - 14}, 0.55);
  view.save(png_path);
}

void plot_sweep(const std::map<std::string, std::vector<Trajectory>>& runs_by_label, const sim::World& world,
                const std::string& png_path, const std::string& title) {
  static const cv::Scalar kPalette[] = {{180, 110, 30}, {40, 130, 240}, {60, 170, 60}, {50, 50, 210},
                                        {170, 90, 150}, {90, 90, 140},  {200, 160, 20}, {130, 130, 130}};
  std::vector<const Trajectory*> sets;
  for (const auto& [label, runs] : runs_by_label)
    for (const auto& t : runs) sets.push_back(&t);
  TopView view(scene_box(world, sets));
  view.grid();
  view.obstacles(world);
  std::vector<LegendEntry> legend{{"obstacle (true)", kObstacleColor, LegendEntry::kFill}};
  std::size_t k = 0;
  for (const auto& [label, runs] : runs_by_label) {
    const cv::Scalar& color = kPalette[k++ % std::size(kPalette)];
    for (const auto& t : runs) view.polyline(t, color, 2);
    legend.push_back({label + " (" + std::to_string(runs.size()) + " runs)", color, LegendEntry::kLine});
  }
  view.frame(title.empty() ? world.name() : title, legend);
  view.save(png_path);
}

void plot_world_route(const sim::World& world, const Grid2D& zone, const Trajectory& mission, const Trajectory& photos,
                      const std::vector<Eigen::Vector2d>& route, const std::string& png_path, const std::string& title) {
  Trajectory route3;
  for (const auto& p : route) route3.emplace_back(p.x(), p.y(), 0.0);
  TopView view(scene_box(world, {&mission, &route3}));
  view.grid();
  view.local_maps({zone}, 0.45);
  view.obstacles(world);
  std::vector<LegendEntry> legend{{"d_safe zone (flight altitude)", cv::Scalar(80, 150, 250), LegendEntry::kFill},
                                  {"obstacle (true)", kObstacleColor, LegendEntry::kFill}};
  view.polyline(mission, kMissionColor, 1);
  legend.push_back({"mission", kMissionColor, LegendEntry::kThinLine});
  for (const auto& p : photos) view.marker(p, kPhotoColor, LegendEntry::kRing, 6);
  if (!photos.empty()) legend.push_back({"photo planned", kPhotoColor, LegendEntry::kRing});
  view.polyline(route3, kTrajectoryColor, 3);
  legend.push_back({"shortest safe route", kTrajectoryColor, LegendEntry::kLine});
  if (!mission.empty()) {
    view.marker(mission.front(), kStartColor, LegendEntry::kDot, 8);
    view.marker(mission.back(), kGoalColor, LegendEntry::kRing, 10);
    legend.push_back({"start", kStartColor, LegendEntry::kDot});
    legend.push_back({"goal", kGoalColor, LegendEntry::kRing});
  }
  view.frame(title, legend);
  view.save(png_path);
}

}  // namespace detour::supervisor

namespace detour::supervisor {

void plot_coverage(const Coverage& c, const std::vector<std::vector<Eigen::Vector2d>>& area,
                   const std::vector<Quad>& footprints, const std::string& png_path, const std::string& title) {
  cv::Mat img(kPlotHeightPx, kPlotWidthPx, CV_8UC3, cv::Scalar(255, 255, 255));
  const int margin = 60;
  const double w = std::max(1.0, c.nx * c.res), h = std::max(1.0, c.ny * c.res);
  const double scale = std::min((kPlotWidthPx - 2.0 * margin) / w, (kPlotHeightPx - 2.0 * margin - 40) / h);
  auto px = [&](const Eigen::Vector2d& p) {  // +y up
    return cv::Point(static_cast<int>(margin + (p.x() - c.origin.x()) * scale),
                     static_cast<int>(kPlotHeightPx - margin - (p.y() - c.origin.y()) * scale));
  };
  for (int j = 0; j < c.ny; ++j)
    for (int i = 0; i < c.nx; ++i) {
      const int v = c.views[j * c.nx + i];
      if (v < 0) continue;
      const bool largest = c.gap_label[j * c.nx + i] == c.largest_label && c.largest_label > 0;
      const cv::Scalar col = v == 0 ? (largest ? cv::Scalar(0, 0, 150) : cv::Scalar(60, 60, 255))
                             : v < c.required ? cv::Scalar(80, 220, 255) : cv::Scalar(110, 200, 110);
      const Eigen::Vector2d a = c.origin + Eigen::Vector2d(i * c.res, j * c.res);
      cv::rectangle(img, px(a), px(a + Eigen::Vector2d(c.res, c.res)), col, cv::FILLED);
    }
  for (const Quad& q : footprints) {
    std::vector<cv::Point> pts;
    for (const auto& p : q) pts.push_back(px(p));
    cv::polylines(img, pts, true, cv::Scalar(90, 90, 90), 1, cv::LINE_AA);
  }
  for (const auto& poly : area) {
    std::vector<cv::Point> pts;
    for (const auto& p : poly) pts.push_back(px(p));
    cv::polylines(img, pts, true, cv::Scalar(200, 80, 0), 2, cv::LINE_AA);
  }
  char buf[256];
  std::snprintf(buf, sizeof buf, "coverage %.1f %%, overlap ok (>= %d views) %.1f %%, largest gap %.2f m2 (dark red)",
                c.coverage_pct, c.required, c.overlap_ok_pct, c.largest_gap_m2);
  cv::putText(img, ascii(title), cv::Point(margin, 30), cv::FONT_HERSHEY_SIMPLEX, 0.7, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  cv::putText(img, buf, cv::Point(margin, 55), cv::FONT_HERSHEY_SIMPLEX, 0.55, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  if (!cv::imwrite(png_path, img)) throw std::runtime_error("cannot write '" + png_path + "'");
}

}  // namespace detour::supervisor
