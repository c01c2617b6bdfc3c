#include "semantic_flight.hpp"

#include <cstdlib>
#include <filesystem>
#include <stdexcept>

#include "io/dataset.hpp"
#include "io/trajectory_io.hpp"
#include "sim/dataset.hpp"
#include "sim/sim_options.hpp"

namespace fieldslam::bench {
namespace {

std::string DatasetDir() {
  if (const char* dir = std::getenv("FIELDSLAM_SEMANTIC_BENCH_DATASET"); dir && *dir) return dir;
  const std::string dir =
      (std::filesystem::temp_directory_path() / "fieldslam_semantic_bench").string();
  sim::SimOptions o = sim::LoadSimOptions(FIELDSLAM_SOURCE_DIR "/configs/sim_forest.yaml");
  o.duration_s = 10.0;
  o.camera.write_color = true;
  sim::GenerateDataset(o, dir);
  return dir;
}

// The image of `images` nearest to `stamp`, within 50 ms (the mapper's max_image_offset_s).
const core::Measurement* Nearest(const std::vector<core::Measurement>& images,
                                 core::Timestamp stamp) {
  const core::Measurement* best = nullptr;
  core::Timestamp best_dt = 50'000'000;
  for (const auto& m : images) {
    const core::Timestamp dt = std::llabs(core::StampOf(m) - stamp);
    if (dt <= best_dt) {
      best_dt = dt;
      best = &m;
    }
  }
  return best;
}

SemanticFlight Load() {
  SemanticFlight f;
  f.dir = DatasetDir();
  io::DatasetOptions options;
  options.stereo = false;
  options.imu = false;
  options.gnss = false;
  options.labels = true;
  const io::DatasetInfo info = io::InspectDataset(f.dir, options);
  options.color = info.has_color;
  f.calibration = info.calibration;
  const core::SE3 T_body_lidar = info.calibration.BodySensor("lidar0").value_or(core::SE3());
  const io::TrajectoryTable truth = io::ReadTum(f.dir + "/groundtruth.tum");

  std::vector<std::shared_ptr<const core::LidarScan>> scans;
  std::vector<core::Measurement> labels, colors;
  auto source = io::OpenDataset(f.dir, options);
  while (auto m = source->Next()) {
    if (const auto* s = std::get_if<std::shared_ptr<const core::LidarScan>>(&*m)) {
      scans.push_back(*s);
    } else if (std::holds_alternative<std::shared_ptr<const core::LabelImage>>(*m)) {
      labels.push_back(*m);
    } else if (std::holds_alternative<std::shared_ptr<const core::ColorImage>>(*m)) {
      colors.push_back(*m);
    }
  }
  std::size_t row = 0;
  for (const auto& scan : scans) {
    const core::Measurement* label = Nearest(labels, scan->stamp_ns);
    if (label == nullptr) continue;
    while (row + 1 < truth.size() && truth.stamps_ns[row] < scan->stamp_ns) ++row;
    SemanticPair p;
    p.data.keyframe_id = static_cast<std::int64_t>(f.pairs.size());
    p.data.stamp_ns = scan->stamp_ns;
    p.data.source = "lidar";
    p.data.scan = scan;
    p.data.T_body_lidar = T_body_lidar;
    p.data.gravity_aligned = true;
    auto points = std::make_shared<std::vector<Eigen::Vector3f>>();
    points->reserve(scan->points.size());
    for (const auto& q : scan->points)
      points->push_back((T_body_lidar * q.position.cast<double>()).cast<float>());
    p.data.points_body = std::move(points);
    Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
    T.topRows<3>() = truth.poses[row];
    p.T_world_body = core::SE3::FromMatrix(T);
    p.label = *label;
    if (const core::Measurement* color = Nearest(colors, scan->stamp_ns)) {
      p.color = *color;
      p.has_color = true;
    }
    f.pairs.push_back(std::move(p));
  }
  if (f.pairs.empty())
    throw std::runtime_error("bench_semantic: no scan with a label image in " + f.dir);
  return f;
}

}  // namespace

const SemanticFlight& Flight() {
  static const SemanticFlight flight = Load();
  return flight;
}

std::unique_ptr<mappers::semantic::KeyframeLabeler> MakeLabeler(const SemanticFlight& flight,
                                                                const std::string& source) {
  namespace ms = mappers::semantic;
  const core::SensorRigCalibration& c = flight.calibration;
  const std::string wanted = source == "classical" ? "color0" : "label0";
  std::optional<core::CameraIntrinsics> intrinsics;
  if (auto it = c.cameras.find(wanted); it != c.cameras.end()) intrinsics = it->second;
  if (auto it = c.cameras.find("cam0"); !intrinsics && it != c.cameras.end())
    intrinsics = it->second;
  if (!intrinsics && c.stereo) intrinsics = c.stereo->left;
  const std::optional<core::SE3> T_body_camera =
      c.BodySensor(wanted) ? c.BodySensor(wanted) : c.BodySensor("cam0");
  if (!intrinsics || !T_body_camera)
    throw std::runtime_error("bench_semantic: no calibration for " + wanted + " or cam0 in " +
                             flight.dir);
  const ms::SemanticOptions& o = flight.options;
  ms::ProjectionLimits limits;
  limits.min_range_m = o.min_range_m;
  limits.max_range_m = o.max_range_m;
  limits.cell_px = o.occlusion_cell_px;
  limits.margin_m = o.occlusion_margin_m;
  limits.margin_rel = o.occlusion_margin_rel;
  std::unique_ptr<ms::LabelSource> labels =
      source == "classical" ? ms::MakeClassicalLabeler(flight.table, o.classical)
                            : ms::MakeImageLabelSource(flight.table, o.label_accuracy);
  return std::make_unique<ms::KeyframeLabeler>(*intrinsics, *T_body_camera, limits,
                                               std::move(labels));
}

}  // namespace fieldslam::bench
