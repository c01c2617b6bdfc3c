#include "apps/run_outputs.hpp"

#include <sys/resource.h>

#include <algorithm>
#include <cinttypes>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "apps/build_info.hpp"
#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "eval/metrics.hpp"
#include "io/trajectory_io.hpp"

namespace fieldslam::apps {

void RunLog::Write(core::LogLevel level, std::string_view message) {
  console_->Write(level, message);
  if (level >= core::LogLevel::kInfo) Keep(level, message);
}

void RunLog::Keep(core::LogLevel level, std::string_view message) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (level >= core::LogLevel::kWarning) ++warnings_;
  text_ += core::ToString(level);
  text_ += ": ";
  text_ += message;
  text_ += "\n";
}

std::size_t RunLog::warnings() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return warnings_;
}

void RunLog::Save(const std::string& path) const {
  std::string text;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    text = text_;
  }
  core::WriteFileAtomically(path, text);
}

namespace {

/// "s.nnnnnnnnn" of a stamp in ns, exact.
std::string StampSeconds(core::Timestamp ns) {
  const bool negative = ns < 0;
  const auto magnitude = static_cast<std::uint64_t>(negative ? -(ns + 1) : ns) + (negative ? 1 : 0);
  char buf[48];
  std::snprintf(buf, sizeof(buf), "%s%" PRIu64 ".%09" PRIu64, negative ? "-" : "",
                static_cast<std::uint64_t>(magnitude / 1000000000U),
                static_cast<std::uint64_t>(magnitude % 1000000000U));
  return buf;
}

std::string Fixed(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.*f", digits, v);
  return buf;
}

/// The body-to-cam0 extrinsic of a KITTI rig (identity when cam0 is the body).
core::SE3 BodyToCam0(const core::SensorRigCalibration& calib) {
  const auto it = calib.T_body_sensor.find("cam0");
  return it == calib.T_body_sensor.end() ? core::SE3::Identity() : it->second;
}

/// KITTI rows: cam0 of every input frame relative to cam0 of the first (first row identity).
io::TrajectoryTable KittiTable(const RunRecord& r, core::Logger& logger) {
  std::size_t held = 0;
  const core::Trajectory frames = SampleTrajectory(r.trajectory, r.frame_stamps, &held);
  if (held > 0) {
    logger.Warn("trajectory_kitti.txt: " + std::to_string(held) + " of " +
                std::to_string(frames.size()) +
                " input frames lie outside the estimated span; they hold the nearest pose");
  }
  const core::SE3 T_body_cam = BodyToCam0(r.info.calibration);
  io::TrajectoryTable table;
  table.source = "trajectory_kitti.txt";
  table.format = io::TrajectoryFormat::kKitti;
  if (frames.empty()) return table;
  const core::SE3 T_cam0_world = (frames.front().T_world_body * T_body_cam).Inverse();
  for (const auto& f : frames) {
    table.poses.push_back((T_cam0_world * f.T_world_body * T_body_cam).Matrix3x4());
    table.stamps_ns.push_back(f.stamp_ns);
    table.stamps_s.push_back(core::ToSeconds(f.stamp_ns));
  }
  return table;
}

nlohmann::json MatrixJson(const core::SE3& T) {
  const Eigen::Matrix4d m = T.Matrix();
  nlohmann::json rows = nlohmann::json::array();
  for (int i = 0; i < 4; ++i) rows.push_back({m(i, 0), m(i, 1), m(i, 2), m(i, 3)});
  return rows;
}

double PeakRssMiB() {
  struct rusage usage {};
  if (getrusage(RUSAGE_SELF, &usage) != 0) return 0.0;
  return static_cast<double>(usage.ru_maxrss) / 1024.0;  // Linux: KiB
}

}  // namespace

core::Trajectory SampleTrajectory(const core::Trajectory& trajectory,
                                  const std::vector<core::Timestamp>& stamps, std::size_t* held) {
  core::Trajectory out;
  std::size_t outside = 0;
  if (trajectory.empty()) {
    if (held) *held = 0;
    return out;
  }
  out.reserve(stamps.size());
  for (const core::Timestamp t : stamps) {
    const auto hi = std::lower_bound(
        trajectory.begin(), trajectory.end(), t,
        [](const core::StampedPose& p, core::Timestamp s) { return p.stamp_ns < s; });
    if (hi == trajectory.end()) {
      ++outside;
      out.push_back({t, trajectory.back().T_world_body});
    } else if (hi->stamp_ns == t) {
      out.push_back({t, hi->T_world_body});
    } else if (hi == trajectory.begin()) {
      ++outside;
      out.push_back({t, trajectory.front().T_world_body});
    } else {
      const auto lo = hi - 1;
      const double s =
          static_cast<double>(t - lo->stamp_ns) / static_cast<double>(hi->stamp_ns - lo->stamp_ns);
      out.push_back({t, core::Interpolate(lo->T_world_body, hi->T_world_body, s)});
    }
  }
  if (held) *held = outside;
  return out;
}

std::vector<std::string> WriteTrajectories(const std::filesystem::path& out, const RunRecord& r,
                                           core::Logger& logger) {
  std::vector<std::string> written;
  const std::string tum = (out / "trajectory.tum").string();
  io::WriteTum(tum, io::FromTrajectory(r.trajectory, tum));
  written.push_back(tum);
  const std::string map = (out / "map.fsmap").string();
  io::WriteMap(map, r.map);
  written.push_back(map);

  if (r.info.format == "kitti") {
    const std::string kitti = (out / "trajectory_kitti.txt").string();
    if (r.frame_stamps.empty()) {
      logger.Warn(
          "no stereo frames or LiDAR scans in the stream: trajectory_kitti.txt not "
          "written (enable dataset.stereo or dataset.lidar)");
    } else {
      io::WriteKitti(kitti, KittiTable(r, logger));
      written.push_back(kitti);
    }
  }

  if (!r.geo_alignment) return written;
  const frontends::GeoAlignment& a = *r.geo_alignment;
  core::Trajectory geo;
  geo.reserve(r.trajectory.size());
  for (const auto& p : r.trajectory) {
    core::SE3 T = a.T_geo_world * p.T_world_body;
    T.translation = a.ToGeo(p.T_world_body.translation);
    geo.push_back({p.stamp_ns, T});
  }
  const std::string enu = (out / "trajectory_enu.tum").string();
  io::WriteTum(enu, io::FromTrajectory(geo, enu));
  written.push_back(enu);
  if (!r.geo_origin) return written;

  const core::LocalEnuFrame frame(*r.geo_origin);
  std::string wgs84 = "stamp_s,latitude_deg,longitude_deg,altitude_m\n";
  std::string utm = "stamp_s,zone,hemisphere,easting_m,northing_m,altitude_m\n";
  for (const auto& p : geo) {
    const core::Geodetic g = frame.ToGeodetic(p.T_world_body.translation);
    const std::string stamp = StampSeconds(p.stamp_ns);
    wgs84 += stamp + "," + Fixed(g.latitude_deg, 9) + "," + Fixed(g.longitude_deg, 9) + "," +
             Fixed(g.altitude_m, 4) + "\n";
    const core::UtmPosition u = core::ToUtm(g);
    utm += stamp + "," + std::to_string(u.zone) + "," + (u.northern ? "N" : "S") + "," +
           Fixed(u.easting_m, 4) + "," + Fixed(u.northing_m, 4) + "," + Fixed(u.altitude_m, 4) +
           "\n";
  }
  const std::string wgs84_path = (out / "trajectory_wgs84.csv").string();
  const std::string utm_path = (out / "trajectory_utm.csv").string();
  core::WriteFileAtomically(wgs84_path, wgs84);
  core::WriteFileAtomically(utm_path, utm);
  written.push_back(wgs84_path);
  written.push_back(utm_path);
  return written;
}

std::string TimingJson(const RunRecord& r) {
  nlohmann::json modules = nlohmann::json::object();
  for (const auto& [module, kinds] : r.timing) {
    for (const auto& [kind, t] : kinds) {
      modules[module][kind] = {
          {"count", t.count},
          {"total_ms", t.total_ms},
          {"ms_per_item", t.count > 0 ? t.total_ms / static_cast<double>(t.count) : 0.0},
          {"median_ms", t.MedianMs()},
          {"max_ms", t.max_ms}};
    }
  }
  std::size_t total = 0;
  for (const auto& [kind, n] : r.measurements) total += n;
  const double stream_s = r.first_stamp_ns && r.last_stamp_ns
                              ? core::ToSeconds(*r.last_stamp_ns - *r.first_stamp_ns)
                              : 0.0;
  nlohmann::json j;
  j["modules"] = modules;
  j["measurements"] = r.measurements;
  j["measurements_total"] = total;
  j["keyframes"] = r.keyframes;
  j["stream_duration_s"] = stream_s;
  j["wall_time_s"] = r.wall_s;
  j["cpu_time_s"] = r.cpu_s;
  j["phases_s"] = {{"read", r.read_s}, {"feed", r.feed_s}, {"finish", r.finish_s}};
  j["realtime_factor"] = r.wall_s > 0.0 ? stream_s / r.wall_s : 0.0;
  j["measurements_per_s_hz"] = r.wall_s > 0.0 ? static_cast<double>(total) / r.wall_s : 0.0;
  j["peak_rss_mib"] = PeakRssMiB();
  j["build"] = {{"version", kFieldslamVersion}, {"git_commit", kFieldslamGitCommit}};
  j["notes"] =
      "modules: ms per call by module and measurement kind ('dataset' = reading, 'backend' = "
      "window solve, marginalization and final batch); realtime_factor = stream_duration_s / "
      "wall_time_s (> 1: faster than real time); wall_time_s covers reading and estimating, "
      "cpu_time_s the same in CPU time (user + system, every thread)";
  return j.dump(2) + "\n";
}

std::string DiagnosticsJson(const RunRecord& r, std::size_t warnings) {
  nlohmann::json j;
  j["modules"] = r.diagnostics;
  j["keyframes"] = r.keyframes;
  j["trajectory_poses"] = r.trajectory.size();
  j["input_frames"] = r.frame_stamps.size();
  j["warnings"] = warnings;
  if (r.interrupted_at_ns) {
    j["interrupted_at_s"] = core::ToSeconds(*r.interrupted_at_ns);
  } else {
    j["interrupted_at_s"] = nullptr;
  }
  j["frontends"] = r.config.estimator.frontends;
  if (r.geo_alignment) {
    const auto& a = *r.geo_alignment;
    j["geo_alignment"] = {{"T_geo_world", MatrixJson(a.T_geo_world)},
                          {"yaw_only", a.yaw_only},
                          {"time_offset_s", a.time_offset_s},
                          {"time_offset_estimated", a.estimate_time_offset},
                          {"scale", a.scale},
                          {"scale_estimated", a.estimate_scale}};
  } else {
    j["geo_alignment"] = nullptr;
  }
  if (r.geo_origin) {
    j["geo_origin"] = {{"latitude_deg", r.geo_origin->latitude_deg},
                       {"longitude_deg", r.geo_origin->longitude_deg},
                       {"altitude_m", r.geo_origin->altitude_m}};
  } else {
    j["geo_origin"] = nullptr;
  }
  return j.dump(2) + "\n";
}

namespace {

/// The ground truth, stamped like the stream (KITTI: times.txt, or the index clock).
io::TrajectoryTable ReadGroundTruth(const RunRecord& r, core::Logger& logger,
                                    const core::LoggerPtr& sink) {
  const std::string& path = r.info.ground_truth_path;
  if (r.info.ground_truth_format != "kitti") {
    return io::ReadTrajectory(path, io::ParseTrajectoryFormat(r.info.ground_truth_format), sink);
  }
  const std::filesystem::path times = !r.info.ground_truth_times_path.empty()
                                          ? std::filesystem::path(r.info.ground_truth_times_path)
                                          : std::filesystem::path(r.info.path) / "times.txt";
  if (r.info.has_times && std::filesystem::exists(times)) {
    return io::ReadKitti(path, times.string(), sink);
  }
  io::TrajectoryTable gt = io::ReadKitti(path, "", sink);
  const double rate = r.config.dataset.kitti.scan_rate_hz;
  logger.Info("ground truth " + path + " stamped by index at " + Fixed(rate, 3) +
              " Hz like the frames");
  for (std::size_t i = 0; i < gt.size(); ++i) {
    const auto ns = static_cast<core::Timestamp>(std::llround(static_cast<double>(i) * 1e9 / rate));
    gt.stamps_ns.push_back(ns);
    gt.stamps_s.push_back(core::ToSeconds(ns));
  }
  return gt;
}

/// A logger handle forwarding to a Logger the caller owns (for APIs taking a LoggerPtr).
class Forward : public core::Logger {
 public:
  explicit Forward(core::Logger& to) : to_(to) {}
  void Write(core::LogLevel level, std::string_view message) override { to_.Write(level, message); }

 private:
  core::Logger& to_;
};

}  // namespace

std::optional<eval::Report> EvaluateRun(const std::filesystem::path& out, const RunRecord& r,
                                        core::Logger& logger) {
  if (r.info.ground_truth_path.empty() || r.trajectory.empty()) return std::nullopt;
  const auto sink = std::make_shared<Forward>(logger);
  eval::Report report;
  report.title = r.command + ": " + r.dataset_path;
  if (r.interrupted_at_ns) {
    report.title += " (INTERRUPTED after t=" + core::FormatSeconds(*r.interrupted_at_ns) + " s)";
  }
  try {
    const io::TrajectoryTable ref = ReadGroundTruth(r, logger, sink);
    io::TrajectoryTable est = r.info.format == "kitti" && !r.frame_stamps.empty()
                                  ? KittiTable(r, *core::NullLogger())
                                  : io::FromTrajectory(r.trajectory, "trajectory.tum");
    est.source =
        (out / (r.info.format == "kitti" && !r.frame_stamps.empty() ? "trajectory_kitti.txt"
                                                                    : "trajectory.tum"))
            .string();
    eval::ReportOptions ro;
    ro.ape.association.max_diff_s = r.config.run.max_time_diff_s;
    ro.ape.alignment.mode = eval::AlignmentMode::kSE3;
    eval::EvalOptions rpe = ro.ape;
    rpe.metric = eval::Metric::kRpe;
    const std::vector<double> along = eval::AccumulatedDistances(est.poses);
    const double length = along.empty() ? 0.0 : along.back();
    if (length >= 2.0 * r.config.run.rpe_delta_m) {
      rpe.rpe.delta = r.config.run.rpe_delta_m;
      rpe.rpe.unit = eval::DeltaUnit::kMeters;
    } else {
      rpe.rpe.delta = 1.0;
      rpe.rpe.unit = eval::DeltaUnit::kFrames;
    }
    ro.rpe = rpe;
    report.reference = ref.source;
    report.estimates.push_back(eval::BuildEstimateReport(ref, est, r.command, ro, sink));
  } catch (const core::Error& e) {
    if (e.kind() == core::ErrorKind::kIo) throw;
    logger.Warn(std::string("evaluation against ") + r.info.ground_truth_path +
                " skipped: " + e.what());
    return std::nullopt;
  }
  return report;
}

}  // namespace fieldslam::apps
