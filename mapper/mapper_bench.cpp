// Mapper benchmark: detour's band integration against OctoMap's own insertPointCloud (plain and
// discretized) on the same analytic frames, in one run, one thread; and the cost of each DEPTH_IMAGE
// encoding (components/core/depth_codec.hpp) against a 16-bit PNG from OpenCV, on the analytic frames and,
// with --log, on a run's recorded DEPTH_IMAGEs. Markdown on stdout, JSON to --out (default
// build/bench/mapper.json).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include <detour/depth_image_t.hpp>
#include <opencv2/imgcodecs.hpp>

#include "components/core/depth_codec.hpp"
#include "mapper/mapper.hpp"
#include "lcmtypes/record_stream.hpp"
#include "mapper/synthetic_scene.hpp"

using namespace detour;
using namespace detour::mapper;

namespace {

// CPU time of this thread: the machine is shared, and wall clock would charge us for others' work.
struct Clock {
  using time_point = double;
  static double now() {
    timespec ts;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
  }
};
double ms_since(double t0) { return Clock::now() - t0; }

struct Pose {
  Eigen::Vector3d p;
  double yaw;
};

// A short forward flight at 5 m with a little sway, towards pillars 5–9 m ahead.
std::vector<Pose> flight(int n) {
  std::vector<Pose> out;
  for (int i = 0; i < n; ++i) out.push_back({{0.15 * i, 0.2 * std::sin(i / 3.0), 5.0 + 0.03 * std::sin(i / 2.0)}, 0.05 * std::sin(i / 4.0)});
  return out;
}

struct Row {
  std::string config;
  double detour_ms = 0, detour_first_ms = 0, octomap_ms = 0, octomap_first_ms = 0, discrete_ms = 0;
  long differ = 0, differ_discrete = 0, compared = 0, log_odds_differ = 0;
  std::size_t detour_bytes = 0, octomap_bytes = 0;
};

struct CodecRow {
  std::string config, encoding;
  double bytes = 0, encode_ms = 0, decode_ms = 0;  // means per frame
  bool lossless = true;                             // decodes to the encoder's millimetres (float: exactly)
};

// Encodes and decodes every frame `reps` times; the mapper's path is decode_depth, the peer is a
// 16-bit grey PNG through cv::imencode/imdecode (the other lossless candidate), at OpenCV's default and level 3.
std::vector<CodecRow> codec_rows(const std::string& config, const std::vector<DepthFrame>& fs, int reps) {
  std::vector<CodecRow> rows;
  const int w = fs.front().width, h = fs.front().height;
  for (DepthEncoding e : {DepthEncoding::kFloat32M, DepthEncoding::kUint16Mm, DepthEncoding::kUint16MmZstd}) {
    CodecRow r{config, encoding_name(e)};
    std::vector<float> out;
    for (const DepthFrame& f : fs) {
      const auto t0 = Clock::now();
      std::vector<uint8_t> bytes;
      for (int k = 0; k < reps; ++k) bytes = encode_depth(f.depth_m, e);
      r.encode_ms += ms_since(t0) / reps;
      const auto t1 = Clock::now();
      for (int k = 0; k < reps; ++k) r.lossless &= decode_depth(static_cast<int>(e), bytes.data(), bytes.size(), w, h, &out).empty();
      r.decode_ms += ms_since(t1) / reps;
      r.bytes += static_cast<double>(bytes.size());
      for (std::size_t i = 0; i < out.size(); ++i)
        r.lossless &= e == DepthEncoding::kFloat32M ? out[i] == f.depth_m[i]
                                                    : std::lround(out[i] * 1000.0) == std::lround(std::min(f.depth_m[i] * 1000.0, 65535.0));
    }
    r.bytes /= fs.size(), r.encode_ms /= fs.size(), r.decode_ms /= fs.size();
    rows.push_back(r);
  }
  // OpenCV's default is level 1 with the RLE strategy; an explicit level switches to zlib's filtered default.
  for (int level : {-1, 3}) {
    CodecRow png{config, level < 0 ? "png (OpenCV default, peer)" : "png level " + std::to_string(level) + " (peer)"};
    const std::vector<int> params = level < 0 ? std::vector<int>{} : std::vector<int>{cv::IMWRITE_PNG_COMPRESSION, level};
    for (const DepthFrame& f : fs) {
      const std::vector<uint8_t> mm = encode_depth(f.depth_m, DepthEncoding::kUint16Mm);
      const cv::Mat img(h, w, CV_16UC1, const_cast<uint8_t*>(mm.data()));
      std::vector<uint8_t> bytes;
      const auto t0 = Clock::now();
      for (int k = 0; k < reps; ++k) cv::imencode(".png", img, bytes, params);
      png.encode_ms += ms_since(t0) / reps;
      cv::Mat back;
      const auto t1 = Clock::now();
      for (int k = 0; k < reps; ++k) back = cv::imdecode(bytes, cv::IMREAD_UNCHANGED);
      png.decode_ms += ms_since(t1) / reps;
      png.bytes += static_cast<double>(bytes.size());
      png.lossless &= back.type() == CV_16UC1 && std::memcmp(back.data, mm.data(), mm.size()) == 0;
    }
    png.bytes /= fs.size(), png.encode_ms /= fs.size(), png.decode_ms /= fs.size();
    rows.push_back(png);
  }
  return rows;
}

// Up to n frames of a recorded run (every k-th DEPTH_IMAGE, spread over the whole flight), any encoding.
std::vector<DepthFrame> frames_from_log(const std::string& path, int n) {
  std::vector<depth_image_t> all;
  record::read_log(path, [&](const record::LogEvent& e) {
    depth_image_t m;
    if (e.channel == channel::kDepthImage && record::decode(e, m)) all.push_back(std::move(m));
    return true;
  });
  std::vector<DepthFrame> out;
  const std::size_t step = std::max<std::size_t>(1, all.size() / std::max(1, n));
  for (std::size_t i = 0; i < all.size() && static_cast<int>(out.size()) < n; i += step) {
    DepthFrame f;
    f.width = all[i].width, f.height = all[i].height;
    if (decode_depth(all[i].encoding, all[i].data.data(), all[i].data.size(), f.width, f.height, &f.depth_m).empty())
      out.push_back(std::move(f));
  }
  if (out.empty()) throw std::runtime_error(path + ": no decodable DEPTH_IMAGE");
  return out;
}

void setup(octomap::OcTree& t, const MapperOptions& o) {
  t.setProbHit(o.prob_hit);
  t.setProbMiss(o.prob_miss);
  t.setClampingThresMin(o.clamp_min);
  t.setClampingThresMax(o.clamp_max);
  t.setOccupancyThres(o.occupancy_threshold);
}

}  // namespace

int main(int argc, char** argv) {
  std::string out = "build/bench/mapper.json";
  std::string log;
  int frames = 10;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--out" && i + 1 < argc) {
      out = argv[++i];
    } else if (a == "--log" && i + 1 < argc) {
      log = argv[++i];
    } else if (a == "--frames" && i + 1 < argc) {
      frames = std::atoi(argv[++i]);
    } else {
      std::fprintf(stderr, "usage: mapper_bench [--out FILE] [--frames N] [--log BUS.lcmlog]\n");
      return 2;
    }
  }
  if (frames < 2) frames = 2;

  const synthetic::Scene scene = synthetic::pillars_and_wall();
  const std::vector<Pose> poses = flight(frames);
  const int sizes[3][2] = {{848, 480}, {424, 240}, {212, 120}};
  const double resolutions[2] = {0.2, 0.1};
  std::vector<Row> rows;
  std::vector<CodecRow> codecs;
  double projection_ms = 0, local_map_ms = 0, local_map_max_ms = 0, local_map_fine_ms = 0;

  for (double res : resolutions) {
    for (const auto& sz : sizes) {
      synthetic::Camera cam;
      cam.width = sz[0];
      cam.height = sz[1];
      std::vector<DepthFrame> fs;
      std::vector<Eigen::Vector3d> centres;
      for (std::size_t i = 0; i < poses.size(); ++i) {
        fs.push_back(synthetic::render(scene, cam, poses[i].p, forward_camera_orientation(poses[i].yaw), 0.033 * i));
        centres.push_back(poses[i].p);
      }
      if (res == resolutions[0]) {
        char cname[32];
        std::snprintf(cname, sizeof cname, "%dx%d", sz[0], sz[1]);
        for (const CodecRow& c : codec_rows(cname, fs, 20)) codecs.push_back(c);
      }
      MapperOptions o;
      o.resolution_m = res;
      Row row;
      char name[64];
      std::snprintf(name, sizeof name, "%dx%d@%.1f", sz[0], sz[1], res);
      row.config = name;

      Mapper m(o);
      double total = 0;
      for (std::size_t i = 0; i < fs.size(); ++i) {
        const auto t0 = Clock::now();
        const IntegrateResult r = m.integrate(fs[i]);
        const double dt = ms_since(t0);
        if (!r.accepted) {
          std::fprintf(stderr, "mapper_bench: frame rejected: %s\n", r.reason.c_str());
          return 1;
        }
        if (i == 0) row.detour_first_ms = dt;
        total += dt;
      }
      row.detour_ms = total / fs.size();
      row.detour_bytes = m.memory_bytes();

      std::vector<octomap::Pointcloud> clouds;
      for (const DepthFrame& f : fs) clouds.push_back(synthetic::peer_cloud(f, o.max_range_m));
      octomap::OcTree peer(res), discrete(res);
      setup(peer, o);
      setup(discrete, o);
      total = 0;
      for (std::size_t i = 0; i < fs.size(); ++i) {
        const octomap::point3d origin(fs[i].position.x(), fs[i].position.y(), fs[i].position.z());
        const auto t0 = Clock::now();
        peer.insertPointCloud(clouds[i], origin, o.max_range_m);
        const double dt = ms_since(t0);
        if (i == 0) row.octomap_first_ms = dt;
        total += dt;
      }
      row.octomap_ms = total / fs.size();
      row.octomap_bytes = peer.memoryUsage();
      total = 0;
      for (std::size_t i = 0; i < fs.size(); ++i) {
        const octomap::point3d origin(fs[i].position.x(), fs[i].position.y(), fs[i].position.z());
        const auto t0 = Clock::now();
        discrete.insertPointCloud(clouds[i], origin, o.max_range_m, false, true);
        total += ms_since(t0);
      }
      row.discrete_ms = total / fs.size();

      const auto d = synthetic::compare_band(m.tree(), peer, m.band_key_min(), m.band_key_max(), centres, o.max_range_m + 1);
      const auto dd =
          synthetic::compare_band(m.tree(), discrete, m.band_key_min(), m.band_key_max(), centres, o.max_range_m + 1);
      row.differ = d.differ;
      row.compared = d.compared;
      row.log_odds_differ = d.log_odds_differ;
      row.differ_discrete = dd.differ;

      if (sz[0] == 424) {
        const Pose& last = poses.back();
        const Eigen::Vector2d drone = last.p.head<2>(), target = drone + Eigen::Vector2d(15.0, 0.0);
        const int reps = 50;
        auto time_local = [&]() {
          const auto t0 = Clock::now();
          std::size_t sink = 0;
          for (int k = 0; k < reps; ++k) sink += m.local_map(drone, target).cells.size();
          if (sink == 0) std::fprintf(stderr, "empty local map\n");
          return ms_since(t0) / reps;
        };
        if (res == 0.2) {
          const auto t0 = Clock::now();
          for (int k = 0; k < reps; ++k) m.rebuild_projection();
          projection_ms = ms_since(t0) / reps;
          local_map_ms = time_local();
          while (m.maximize_map()) {
          }
          local_map_max_ms = time_local();
        } else {
          local_map_fine_ms = time_local();
        }
      }
      rows.push_back(row);
      std::fprintf(stderr, "mapper_bench: %s done\n", name);
    }
  }

  std::printf("# mapper_bench\n\n%d frames of a forward flight at 5 m past 2×1 m pillars and a wall (band [3.5, 6.5] m, "
              "range 10 m, camera 87°×58°); mean CPU ms per frame, one thread. `octomap` is OcTree::insertPointCloud "
              "(the cloud prepared beforehand, not timed); detour's time includes deprojection and the projected "
              "map update. Disagreement: band voxels whose class (unknown/free/occupied) differs from octomap's "
              "after all frames.\n\n",
              frames);
  std::printf("| config | detour ms | octomap ms | octomap-discretized ms | speed-up | detour 1st frame ms | octomap 1st "
              "frame ms | disagreement (of band voxels) | log-odds differ | vs discretized | detour MB | octomap MB |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  for (const Row& r : rows)
    std::printf("| %s | %.2f | %.1f | %.1f | %.0f× | %.2f | %.1f | %ld (of %ld) | %ld | %ld | %.2f | %.2f |\n",
                r.config.c_str(), r.detour_ms, r.octomap_ms, r.discrete_ms, r.octomap_ms / r.detour_ms,
                r.detour_first_ms, r.octomap_first_ms, r.differ, r.compared, r.log_odds_differ, r.differ_discrete,
                r.detour_bytes / 1e6, r.octomap_bytes / 1e6);
  std::printf("\n| 2-D step | ms |\n|---|---|\n");
  std::printf("| re-walk projection of the band (octomap_server style; detour updates it incrementally) @0.2 | %.3f |\n",
              projection_ms);
  std::printf("| local map 15 m ahead, d_corner 6 m @0.2 | %.3f |\n", local_map_ms);
  std::printf("| local map 15 m ahead, after 4 maximize_map (d_corner 30 m) @0.2 | %.3f |\n", local_map_max_ms);
  std::printf("| local map 15 m ahead, d_corner 6 m @0.1 | %.3f |\n", local_map_fine_ms);
  if (!log.empty()) {
    try {
      const std::vector<DepthFrame> recorded = frames_from_log(log, 100);
      char cname[64];
      std::snprintf(cname, sizeof cname, "%dx%d recorded (%zu)", recorded.front().width, recorded.front().height,
                    recorded.size());
      for (const CodecRow& c : codec_rows(cname, recorded, 20)) codecs.push_back(c);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "mapper_bench: --log: %s\n", e.what());
      return 1;
    }
  }
  std::printf("\n## DEPTH_IMAGE encodings\n\nThe analytic frames above (and, with --log, up to 100 of a run's "
              "recorded frames spread over the flight); bytes of the data field, CPU ms per frame (mean of 20 "
              "repetitions); decode is what the mapper and detour-inspect do per frame (decode_depth, to float "
              "metres), encode what the simulator does.\n\n");
  std::printf("| frame | encoding | bytes | vs float32_m | encode ms | decode ms | lossless (mm) |\n|---|---|---|---|---|---|---|\n");
  for (const CodecRow& c : codecs) {
    double float_bytes = 0;
    for (const CodecRow& d : codecs)
      if (d.config == c.config && d.encoding == "float32_m") float_bytes = d.bytes;
    std::printf("| %s | %s | %.0f | %.0f× | %.3f | %.3f | %s |\n", c.config.c_str(), c.encoding.c_str(), c.bytes,
                float_bytes / c.bytes, c.encode_ms, c.decode_ms, c.lossless ? "yes" : "NO");
  }

  std::filesystem::path op(out);
  if (op.has_parent_path()) std::filesystem::create_directories(op.parent_path());
  std::ofstream js(out);
  js << "{\n  \"frame_ms\": {\n";
  bool first = true;
  for (const Row& r : rows) {
    const std::pair<const char*, double> vals[3] = {
        {"detour", r.detour_ms}, {"octomap", r.octomap_ms}, {"octomap-discretized", r.discrete_ms}};
    for (const auto& [k, v] : vals) {
      js << (first ? "" : ",\n") << "    \"" << k << " " << r.config << "\": " << v;
      first = false;
    }
  }
  js << "\n  },\n  \"disagreement_cells\": {\n";
  for (std::size_t i = 0; i < rows.size(); ++i)
    js << "    \"" << rows[i].config << "\": " << rows[i].differ << (i + 1 < rows.size() ? ",\n" : "\n");
  js << "  },\n  \"projection_ms\": " << projection_ms << ",\n  \"local_map_ms\": " << local_map_ms << ",\n";
  js << "  \"depth_codecs\": {\n";
  for (std::size_t i = 0; i < codecs.size(); ++i)
    js << "    \"" << codecs[i].encoding << " " << codecs[i].config << "\": {\"bytes\": " << codecs[i].bytes
       << ", \"encode_ms\": " << codecs[i].encode_ms << ", \"decode_ms\": " << codecs[i].decode_ms
       << ", \"lossless\": " << (codecs[i].lossless ? "true" : "false") << "}" << (i + 1 < codecs.size() ? ",\n" : "\n");
  js << "  }\n}\n";
  if (!js) {
    std::fprintf(stderr, "mapper_bench: cannot write %s\n", out.c_str());
    return 1;
  }
  return 0;
}
