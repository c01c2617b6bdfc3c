#include "mappers/vegetation/plant_sonar.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <unordered_map>

#include "core/error.hpp"
#include "io/dataset.hpp"
#include "io/sonar_stream.hpp"
#include "io/trajectory_io.hpp"

namespace fieldslam::mappers::vegetation {

namespace {

constexpr double kMaxAxisSpreadRad = 10.0 * M_PI / 180.0;

struct Beam {
  Eigen::Vector3d origin, axis, b1, b2;
  double range = 0.0;  // echo range, or the free-space reach of a reading without echo
  double cos_half = 1.0, half = 0.0;
  bool echo = false;
};

// The readings' free-space footprints on the plane across the mean beam axis, hashed into
// square cells: a reading's cone, to its range, projects within r sin(half + its tilt from the
// mean axis) of its sensor, and the reading is listed in every cell that disc's square touches;
// a sample then looks only at its own cell. One long range costs that reading more cells, not
// every sample more candidates.
class BeamGrid {
 public:
  BeamGrid(const std::vector<Beam>& beams, const Eigen::Vector3d& axis, double cell)
      : cell_(std::max(cell, 1e-3)) {
    e1_ = axis.unitOrthogonal();
    e2_ = axis.cross(e1_);
    for (std::size_t j = 0; j < beams.size(); ++j) {
      const Beam& b = beams[j];
      const double tilt = std::acos(std::clamp(b.axis.dot(axis), -1.0, 1.0));
      const double reach = b.range * std::sin(std::min(b.half + tilt, 0.5 * M_PI));
      const Eigen::Vector2d c(b.origin.dot(e1_), b.origin.dot(e2_));
      const auto [x0, y0] = Cell(c - Eigen::Vector2d::Constant(reach));
      const auto [x1, y1] = Cell(c + Eigen::Vector2d::Constant(reach));
      for (long x = x0; x <= x1; ++x) {
        for (long y = y0; y <= y1; ++y) cells_[Pack(x, y)].push_back(j);
      }
    }
  }
  template <class F>
  bool Any(const Eigen::Vector3d& p, F&& f) const {
    const auto [cx, cy] = Cell(Eigen::Vector2d(p.dot(e1_), p.dot(e2_)));
    const auto it = cells_.find(Pack(cx, cy));
    if (it == cells_.end()) return false;
    return std::any_of(it->second.begin(), it->second.end(), f);
  }

 private:
  std::pair<long, long> Cell(const Eigen::Vector2d& q) const {
    return {static_cast<long>(std::floor(q.x() / cell_)),
            static_cast<long>(std::floor(q.y() / cell_))};
  }
  static long long Pack(long x, long y) {
    // Shifted as unsigned: a left shift of a negative cell index is undefined behaviour.
    return static_cast<long long>((static_cast<unsigned long long>(x) << 32) ^
                                  (static_cast<unsigned long long>(y) & 0xffffffffULL));
  }
  double cell_;
  Eigen::Vector3d e1_, e2_;
  std::unordered_map<long long, std::vector<std::size_t>> cells_;
};

std::vector<Beam> MakeBeams(const std::vector<SonarReadingPose>& readings, double* max_range) {
  std::vector<Beam> beams;
  beams.reserve(readings.size());
  *max_range = 0.0;
  for (const auto& r : readings) {
    Beam b;
    b.origin = r.T_world_sonar.translation;
    b.axis = (r.T_world_sonar.rotation * Eigen::Vector3d::UnitX()).normalized();
    b.b1 = b.axis.unitOrthogonal();
    b.b2 = b.axis.cross(b.b1);
    b.half = 0.5 * r.reading.cone_rad;
    b.cos_half = std::cos(b.half);
    b.echo = r.reading.valid && std::isfinite(r.reading.range_m) && r.reading.range_m > 0.0;
    b.range = b.echo ? r.reading.range_m : 0.0;
    if (b.echo) *max_range = std::max(*max_range, b.range);
    beams.push_back(b);
  }
  for (Beam& b : beams) {
    if (!b.echo) b.range = *max_range;  // no echo: free up to the longest range seen
  }
  return beams;
}

// The median echo range (the typical footprint sets the grid's cell).
double MedianRange(const std::vector<Beam>& beams) {
  std::vector<double> r;
  for (const Beam& b : beams)
    if (b.echo) r.push_back(b.range);
  if (r.empty()) return 0.0;
  std::nth_element(r.begin(), r.begin() + static_cast<std::ptrdiff_t>(r.size() / 2), r.end());
  return r[r.size() / 2];
}

// Cap samples of beam b: the axis, then rings k = 1..rings of 6k samples.
std::vector<Eigen::Vector3d> CapSamples(const Beam& b, int rings) {
  std::vector<Eigen::Vector3d> out{b.origin + b.range * b.axis};
  for (int k = 1; k <= rings; ++k) {
    const double theta = b.half * k / rings;
    for (int m = 0; m < 6 * k; ++m) {
      const double phi = 2.0 * M_PI * m / (6 * k);
      const Eigen::Vector3d d = std::cos(theta) * b.axis +
                                std::sin(theta) * (std::cos(phi) * b.b1 + std::sin(phi) * b.b2);
      out.push_back(b.origin + b.range * d);
    }
  }
  return out;
}

}  // namespace

SonarCloud SonarConePoints(const std::vector<SonarReadingPose>& readings,
                           const PlantSonarOptions& options, core::Logger& logger) {
  SonarCloud cloud;
  cloud.readings = readings.size();
  double max_range = 0.0;
  const std::vector<Beam> beams = MakeBeams(readings, &max_range);
  Eigen::Vector3d mean_axis = Eigen::Vector3d::Zero();
  double max_half = 0.0;
  for (const Beam& b : beams) {
    mean_axis += b.axis;
    max_half = std::max(max_half, b.half);
  }
  bool carve = options.carve && !beams.empty() && mean_axis.norm() > 1e-9;
  if (carve) {
    mean_axis.normalize();
    for (const Beam& b : beams) {
      if (std::acos(std::clamp(b.axis.dot(mean_axis), -1.0, 1.0)) > kMaxAxisSpreadRad) {
        logger.Warn(
            "sonar: beam directions differ from their mean by more than 10 deg (not a "
            "gantry scan); echoes kept on their caps without carving");
        carve = false;
        break;
      }
    }
  }
  cloud.carving = carve;
  std::optional<BeamGrid> grid;
  if (carve) grid.emplace(beams, mean_axis, MedianRange(beams) * std::sin(max_half));
  const double tol = options.carve_tolerance_m;
  for (std::size_t i = 0; i < beams.size(); ++i) {
    if (!beams[i].echo) continue;
    ++cloud.valid;
    for (const Eigen::Vector3d& p : CapSamples(beams[i], options.cap_rings)) {
      ++cloud.samples;
      const bool carved = carve && grid->Any(p, [&](std::size_t j) {
        if (j == i) return false;
        const Beam& b = beams[j];
        const Eigen::Vector3d v = p - b.origin;
        const double dist = v.norm();
        return dist < b.range - tol && v.dot(b.axis) >= b.cos_half * dist;
      });
      if (carved) {
        ++cloud.carved;
      } else {
        cloud.points.push_back(p);
      }
    }
  }
  return cloud;
}

namespace {

core::Trajectory LoadPoses(const std::string& dataset_dir, const std::string& trajectory,
                           const io::DatasetInfo& info, const core::LoggerPtr& logger) {
  io::TrajectoryTable table;
  if (trajectory.empty()) {
    if (info.ground_truth_path.empty()) {
      core::ThrowNotFound(dataset_dir,
                          "no ground truth trajectory found for the sonar's poses (give a "
                          "trajectory, e.g. a run's trajectory.tum)");
    }
    table = io::ReadTrajectory(info.ground_truth_path,
                               io::ParseTrajectoryFormat(info.ground_truth_format), logger);
  } else {
    table = io::ReadTrajectory(trajectory, io::SniffTrajectoryFormat(trajectory), logger);
  }
  if (!table.has_stamps()) {
    core::ThrowInput(table.source, std::nullopt, "trajectory has no time stamps");
  }
  core::Trajectory poses = table.ToTrajectory();
  if (table.stamps_ns.empty()) {
    for (std::size_t k = 0; k < poses.size(); ++k) {
      poses[k].stamp_ns = static_cast<core::Timestamp>(std::llround(table.stamps_s[k] * 1e9));
    }
  }
  std::stable_sort(poses.begin(), poses.end(),
                   [](const auto& a, const auto& b) { return a.stamp_ns < b.stamp_ns; });
  return poses;
}

// The pose at t interpolated between the neighbouring poses, nullopt outside the span.
std::optional<core::SE3> PoseAt(const core::Trajectory& poses, core::Timestamp t) {
  if (poses.empty() || t < poses.front().stamp_ns || t > poses.back().stamp_ns) return {};
  const auto it = std::lower_bound(poses.begin(), poses.end(), t,
                                   [](const auto& p, core::Timestamp s) { return p.stamp_ns < s; });
  if (it->stamp_ns == t || it == poses.begin()) return it->T_world_body;
  const auto& a = *(it - 1);
  const double s =
      static_cast<double>(t - a.stamp_ns) / static_cast<double>(it->stamp_ns - a.stamp_ns);
  return core::Interpolate(a.T_world_body, it->T_world_body, s);
}

}  // namespace

std::vector<Eigen::Vector3d> SonarPoints(const std::string& dataset_dir,
                                         const std::string& trajectory, const PlantOptions& options,
                                         core::Logger& logger) {
  const core::LoggerPtr log(&logger, [](core::Logger*) {});
  const io::DatasetInfo info = io::InspectDataset(dataset_dir);
  const io::EurocLayout layout = io::FindEurocLayout(dataset_dir);
  if (layout.sonar_csv.empty()) {
    core::ThrowNotFound((std::filesystem::path(layout.mav0_dir) / "sonar0" / "data.csv").string(),
                        "the dataset has no sonar0 readings");
  }
  const io::SonarSensor sensor =
      layout.sonar_yaml.empty() ? io::SonarSensor{} : io::ReadSonarSensorYaml(layout.sonar_yaml);
  const core::Trajectory poses = LoadPoses(dataset_dir, trajectory, info, log);
  std::vector<SonarReadingPose> readings;
  std::size_t outside = 0;
  for (const core::SonarRange& r : io::ReadSonarCsv(layout.sonar_csv, sensor, log)) {
    const auto T = PoseAt(poses, r.stamp_ns);
    if (!T) {
      ++outside;
      continue;
    }
    readings.push_back({r, *T * sensor.T_body_sonar});
  }
  if (outside > 0) {
    logger.Warn("sonar: " + std::to_string(outside) + " of " +
                std::to_string(outside + readings.size()) +
                " readings lie outside the trajectory's time span; skipped");
  }
  SonarCloud cloud = SonarConePoints(readings, options.sonar, logger);
  logger.Info("sonar: " + std::to_string(cloud.valid) + " echoes of " +
              std::to_string(cloud.readings) + " readings, " + std::to_string(cloud.points.size()) +
              " points (" + std::to_string(cloud.carved) + " of " + std::to_string(cloud.samples) +
              " cap samples carved)");
  return std::move(cloud.points);
}

std::optional<core::Geodetic> DatasetEnuOrigin(const std::string& dataset_dir) {
  const std::filesystem::path path =
      std::filesystem::path(dataset_dir) / "ground_truth" / "world.yaml";
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) return std::nullopt;
  try {
    const YAML::Node o = YAML::LoadFile(path.string())["origin"];
    if (!o || !o["latitude_deg"] || !o["longitude_deg"]) return std::nullopt;
    core::Geodetic g;
    g.latitude_deg = o["latitude_deg"].as<double>();
    g.longitude_deg = o["longitude_deg"].as<double>();
    g.altitude_m = o["altitude_m"] ? o["altitude_m"].as<double>() : 0.0;
    return g;
  } catch (const YAML::Exception&) {
    return std::nullopt;
  }
}

}  // namespace fieldslam::mappers::vegetation
