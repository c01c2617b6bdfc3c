#include "api/system.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <limits>
#include <map>
#include <mutex>
#include <optional>

#include "api/saved_map.hpp"
#include "backends/backend_options.hpp"
#include "backends/estimator.hpp"
#include "core/config.hpp"
#include "core/error.hpp"
#include "frontends/builtin_frontends.hpp"
#include "io/dataset.hpp"
#include "io/map_file.hpp"
#include "mappers/mapper_host.hpp"
#include "mappers/mapper_registry.hpp"

namespace fieldslam::api {

const char* ToString(TrackingStatus status) {
  switch (status) {
    case TrackingStatus::kInitializing:
      return "initializing";
    case TrackingStatus::kTracking:
      return "tracking";
    case TrackingStatus::kDegenerate:
      return "degenerate";
    case TrackingStatus::kLost:
      return "lost";
  }
  return "unknown";
}

struct Recording::Impl {
  core::SensorRigCalibration calibration;
  std::unique_ptr<io::MeasurementSource> source;
};

Recording::Recording(const std::string& dataset_dir, const std::string& config,
                     core::LoggerPtr logger)
    : impl_(std::make_unique<Impl>()) {
  const auto options = core::LoadConfigSection<io::DatasetOptions>(config, "dataset");
  impl_->calibration = io::InspectDataset(dataset_dir, options).calibration;
  impl_->source = io::OpenDataset(dataset_dir, options, std::move(logger));
}

Recording::~Recording() = default;

std::optional<core::Measurement> Recording::Next() { return impl_->source->Next(); }

const core::SensorRigCalibration& Recording::calibration() const { return impl_->calibration; }

namespace {

[[noreturn]] void Reject(const std::string& message) {
  throw core::Error(core::ErrorKind::kInvalidArgument, core::ErrorLocation{}, message);
}

std::unique_ptr<backends::Estimator> MakeEstimator(const SystemOptions& o,
                                                   backends::EstimatorOptions& eo) {
  std::vector<core::ConfigOverride> overrides;
  for (const auto& s : o.overrides) overrides.push_back(core::ParseOverride(s));
  eo = core::LoadConfigSection<backends::EstimatorOptions>(o.config, "estimator", overrides);
  const auto wo = core::LoadConfigSection<backends::WindowOptions>(o.config, "backend", overrides);
  const frontends::FrontendRegistry registry = frontends::DefaultFrontendRegistry();
  registry.Check(eo.frontends, o.config);
  if (eo.frontends.empty()) {
    core::ErrorLocation loc;
    loc.file = o.config;
    loc.key = "estimator.frontends";
    throw core::Error(core::ErrorKind::kConfig, loc, "no frontend to run");
  }
  frontends::FrontendSetup setup;
  setup.load_section = core::FileSectionLoader(o.config, overrides, registry.Sections());
  setup.calibration = o.calibration;
  setup.window_size = wo.window_size;
  setup.logger = o.logger;
  return std::make_unique<backends::Estimator>(eo, wo, registry.CreateAll(eo.frontends, setup),
                                               o.logger);
}

// The mappers of mapping.mappers fed by `estimator` (nullptr when none is named).
std::unique_ptr<mappers::MapperHost> MakeMapperHost(const SystemOptions& o,
                                                    backends::Estimator& estimator) {
  std::vector<core::ConfigOverride> overrides;
  for (const auto& s : o.overrides) overrides.push_back(core::ParseOverride(s));
  const auto mapping =
      core::LoadConfigSection<mappers::MappingOptions>(o.config, "mapping", overrides);
  if (mapping.mappers.empty()) return nullptr;
  const mappers::MapperRegistry registry = mappers::DefaultMapperRegistry();
  registry.Check(mapping.mappers, o.config);
  mappers::MapperSetup setup;
  setup.load_section = core::FileSectionLoader(o.config, overrides, registry.Sections());
  setup.logger = o.logger;
  setup.calibration = o.calibration;
  auto host = std::make_unique<mappers::MapperHost>(
      mapping, registry.CreateAll(mapping.mappers, setup), estimator.pose_bus(), o.logger);
  estimator.SetKeyframeDataSink(host.get());
  return host;
}

}  // namespace

struct System::Impl {
  SystemOptions options;
  backends::EstimatorOptions estimator_options;
  std::unique_ptr<backends::Estimator> estimator;
  std::optional<io::SavedMap> localizing_on;     // estimator.mode localize: the loaded map
  std::unique_ptr<mappers::MapperHost> mappers;  // mapping.mappers (after the estimator)
  std::vector<io::MapLayerFile> final_layers;    // of WriteLayers after Finish (SaveMap's)
  bool serving = false;            // ServeMappers runs: Push leaves the mappers to it (under mutex)
  std::condition_variable served;  // ServeMappers returned
  mutable std::mutex mutex;
  std::map<std::string, core::Timestamp> newest_of_stream;
  std::optional<core::Timestamp> newest;      // of any stream
  std::optional<core::Timestamp> newest_imu;  // the IMU's
  std::uint64_t accepted = 0;
  bool finished = false;

  void Check(const core::Measurement& m) const {
    const char* kind = core::KindOf(m);
    const core::Timestamp stamp = core::StampOf(m);
    if (finished)
      Reject(std::string(kind) + " at t=" + core::FormatSeconds(stamp) +
             " s rejected: the system has finished");
    const auto it = newest_of_stream.find(kind);
    if (it != newest_of_stream.end() && stamp <= it->second)
      Reject(std::string(kind) + " at t=" + core::FormatSeconds(stamp) +
             " s rejected: " + (stamp == it->second ? "the same stamp as" : "older than") +
             " the previous " + kind + " at t=" + core::FormatSeconds(it->second) + " s");
    // Images go to the mappers, which pair them with keyframes by stamp: a segmentation
    // network's label image may come late (only its own stream's order is checked).
    const bool image = std::holds_alternative<std::shared_ptr<const core::LabelImage>>(m) ||
                       std::holds_alternative<std::shared_ptr<const core::ColorImage>>(m);
    const core::Timestamp slack = core::FromSeconds(estimator_options.max_stamp_regression_s);
    if (!image && newest && stamp < *newest - slack)
      Reject(std::string(kind) + " at t=" + core::FormatSeconds(stamp) +
             " s rejected: older than the newest measurement at t=" + core::FormatSeconds(*newest) +
             " s by more than estimator.max_stamp_regression_s");
  }

  MapQuality Quality() const {
    MapQuality q;
    // The frontend that localizes (Estimator::LoadMap checked there is one): the LiDAR's
    // when both do.
    core::Counters lidar = estimator->FrontendCounters("lidar");
    if (lidar.ValueOr("map_keyframes", 0.0) <= 0.0) lidar = estimator->FrontendCounters("visual");
    q.inlier_ratio = lidar.ValueOr("map_inlier_ratio", 0.0);
    q.weakest_sigma = lidar.ValueOr("map_weakest_sigma", 0.0);
    if (q.weakest_sigma >= 1e9) q.weakest_sigma = std::numeric_limits<double>::infinity();
    q.good = lidar.ValueOr("map_fit_good", 0.0) > 0.0;
    q.lost = lidar.ValueOr("map_lost", 0.0) > 0.0;
    q.map_points = lidar.ValueOr("map_points", 0.0);
    return q;
  }

  LatestState StatusOf(const backends::KeyframeRecord& k) const {
    LatestState out;
    out.keyframe_id = k.id;
    out.covariance = k.covariance;
    out.status = TrackingStatus::kTracking;
    const double behind_s = static_cast<double>(*newest - k.state.stamp_ns) * 1e-9;
    double step_sigma = 0.0;
    if (const auto step = estimator->NewestStepCovariance()) {
      const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> t(step->topLeftCorner<3, 3>());
      step_sigma = std::sqrt(std::max(0.0, t.eigenvalues().maxCoeff()));
    }
    if (localizing_on) out.localization = Quality();
    if (behind_s > options.lost_after_s) {
      out.status = TrackingStatus::kLost;
      out.reason = "no keyframe for " + core::FormatSeconds(core::FromSeconds(behind_s)) + " s";
    } else if (out.localization && out.localization->lost) {
      out.status = TrackingStatus::kLost;
      out.reason = "not found in the map: searching all of it";
    } else if (out.localization && !out.localization->good) {
      out.status = TrackingStatus::kDegenerate;
      out.reason = "the newest keyframe did not fit the map";
    } else if (out.localization && out.localization->weakest_sigma > options.degenerate_sigma_m) {
      out.status = TrackingStatus::kDegenerate;
      out.reason = "the map constrains the newest keyframe's weakest direction to " +
                   std::to_string(out.localization->weakest_sigma) + " m (1 sigma)";
    } else if (step_sigma > options.degenerate_sigma_m) {
      out.status = TrackingStatus::kDegenerate;
      out.reason = "the newest motion's sigma is " + std::to_string(step_sigma) +
                   " m along its weakest direction";
    }
    return out;
  }
};

System::System(const SystemOptions& options) : impl_(std::make_unique<Impl>()) {
  impl_->options = options;
  impl_->estimator = MakeEstimator(options, impl_->estimator_options);
  impl_->localizing_on =
      LoadMapToLocalize(*impl_->estimator, impl_->estimator_options, options.config);
  impl_->mappers = MakeMapperHost(options, *impl_->estimator);
}

System::~System() {
  // A ServeMappers still running returns once the host is closed; it must before Impl goes.
  if (!impl_->mappers) return;
  impl_->mappers->Close();
  std::unique_lock<std::mutex> lock(impl_->mutex);
  impl_->served.wait(lock, [this] { return !impl_->serving; });
}

void System::Push(const core::Measurement& m) {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  impl_->Check(m);
  const core::Timestamp stamp = core::StampOf(m);
  // Label and colour images are the mappers' (mappers/semantic), not the estimator's.
  if (std::holds_alternative<std::shared_ptr<const core::LabelImage>>(m) ||
      std::holds_alternative<std::shared_ptr<const core::ColorImage>>(m)) {
    if (impl_->mappers) impl_->mappers->AcceptImage(m);
  } else {
    impl_->estimator->Feed(m);
  }
  if (impl_->mappers && !impl_->serving) impl_->mappers->Drain();
  impl_->newest_of_stream[core::KindOf(m)] = stamp;
  if (std::string(core::KindOf(m)) != "label" && std::string(core::KindOf(m)) != "color")
    impl_->newest = impl_->newest ? std::max(*impl_->newest, stamp) : stamp;
  if (std::holds_alternative<core::ImuSample>(m)) impl_->newest_imu = stamp;
  impl_->accepted += 1;
}

LatestState System::Latest() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  const std::optional<backends::KeyframeRecord> newest = impl_->estimator->NewestKeyframe();
  if (!newest || !impl_->newest) {
    LatestState out;
    out.reason = "no keyframe yet";
    return out;
  }
  LatestState out = impl_->StatusOf(*newest);
  const core::Timestamp at = impl_->newest_imu.value_or(*impl_->newest);
  out.state = impl_->estimator->PredictPublished(at).value_or(newest->state);
  return out;
}

std::shared_ptr<core::PoseSubscription> System::Subscribe() {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->estimator->pose_bus().Subscribe();
}

void System::Finish() {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  if (impl_->finished) return;
  impl_->finished = true;
  impl_->estimator->Finish();
  if (!impl_->mappers) return;
  impl_->mappers->Close();
  if (!impl_->serving) impl_->mappers->Drain();
}

void System::ServeMappers() {
  {
    std::lock_guard<std::mutex> lock(impl_->mutex);
    if (!impl_->mappers || impl_->finished || impl_->serving) return;
    impl_->serving = true;
  }
  impl_->mappers->Serve();  // returns after Finish (or the destructor) closed the host
  {
    std::lock_guard<std::mutex> lock(impl_->mutex);
    impl_->serving = false;
  }
  impl_->served.notify_all();
}

std::vector<LayerFiles> System::WriteLayers(const std::string& dir) {
  std::unique_lock<std::mutex> lock(impl_->mutex);
  std::vector<LayerFiles> out;
  if (!impl_->mappers) return out;
  const bool final = impl_->finished;
  if (final) impl_->served.wait(lock, [this] { return !impl_->serving; });
  mappers::LayerContext ctx;
  ctx.out_dir = dir;
  ctx.geo_origin = impl_->estimator->geo_origin();
  if (const auto a = impl_->estimator->geo_alignment()) ctx.T_geo_world = a->T_geo_world;
  if (!impl_->estimator->geo_alignment()) ctx.geo_origin.reset();
  // A snapshot while ServeMappers feeds them needs only the host's own lock: Push goes on.
  if (!final && impl_->serving) lock.unlock();
  const std::vector<mappers::LayerOutput> written = impl_->mappers->WriteLayers(ctx);
  for (const mappers::LayerOutput& o : written) {
    LayerFiles f{o.mapper, o.files, {}};
    for (const mappers::LayerFigure& figure : o.figures) f.figures[figure.key] = figure.value;
    out.push_back(std::move(f));
  }
  if (final) impl_->final_layers = LayerFilesOf(written);
  return out;
}

std::uint64_t System::WaitForLayers(std::uint64_t seen, double timeout_s) const {
  if (!impl_->mappers) return 0;
  const auto timeout = std::chrono::milliseconds(
      static_cast<std::int64_t>(std::max(0.0, std::min(timeout_s, 1e6)) * 1e3));
  return impl_->mappers->WaitForRevision(seen, timeout);
}

std::vector<MapLayer> System::MapLayers() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  const std::vector<io::MapLayerFile>& files =
      impl_->localizing_on ? impl_->localizing_on->layers : impl_->final_layers;
  std::vector<MapLayer> out;
  for (const io::MapLayerFile& f : files) out.push_back({f.mapper, f.name, f.bytes});
  return out;
}

void System::SaveMap(const std::string& path) const {
  io::SavedMap map;
  {
    std::lock_guard<std::mutex> lock(impl_->mutex);
    if (impl_->localizing_on) {
      map = *impl_->localizing_on;
    } else {
      map = SavedMapOf(*impl_->estimator);
      map.layers = impl_->final_layers;
    }
  }
  io::WriteMap(path, map);
}

core::Trajectory System::Trajectory() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->estimator->Trajectory();
}

std::uint64_t System::accepted() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->accepted;
}

}  // namespace fieldslam::api
