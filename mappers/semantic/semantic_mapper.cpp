#include "mappers/semantic/semantic_mapper.hpp"

#include <algorithm>
#include <cmath>

#include "core/error.hpp"
#include "core/strings.hpp"
#include "mappers/semantic/semantic_outputs.hpp"

namespace fieldslam::mappers::semantic {
namespace {

[[noreturn]] void ConfigError(const std::string& message) {
  throw core::Error(core::ErrorKind::kConfig, core::ErrorLocation{}, "semantic: " + message);
}

ClassTable LoadTable(const SemanticOptions& o) {
  return o.classes_file.empty() ? ClassTable::Default() : ClassTable::FromCsv(o.classes_file);
}

ConfusionModel LoadModel(const SemanticOptions& o, const ClassTable& table) {
  if (!o.confusion_matrix.empty())
    return ConfusionModel::FromMatrix(table.size(), o.confusion_matrix);
  return ConfusionModel::Uniform(table.size(), o.label_accuracy, table.none().value_or(-1));
}

// The camera the images come from: its intrinsics and extrinsics from the dataset, the
// label/colour stream's own sensor.yaml first, cam0's (the simulator's labels are cam0's
// pixels) when the stream has none.
std::unique_ptr<KeyframeLabeler> MakeLabeler(const SemanticOptions& o, const ClassTable& table,
                                             const core::SensorRigCalibration& calibration,
                                             std::string* camera) {
  const std::string wanted =
      !o.camera.empty() ? o.camera : (o.source == "classical" ? "color0" : "label0");
  *camera = wanted;
  std::optional<core::CameraIntrinsics> intrinsics;
  if (auto it = calibration.cameras.find(wanted); it != calibration.cameras.end())
    intrinsics = it->second;
  std::optional<core::SE3> T_body_camera = calibration.BodySensor(wanted);
  if (o.camera.empty() && (!intrinsics || !T_body_camera)) {
    if (auto it = calibration.cameras.find("cam0"); !intrinsics && it != calibration.cameras.end())
      intrinsics = it->second;
    if (!intrinsics && calibration.stereo) intrinsics = calibration.stereo->left;
    if (!T_body_camera) T_body_camera = calibration.BodySensor("cam0");
    if (intrinsics && T_body_camera) *camera = wanted + " (cam0's calibration)";
  }
  if (!T_body_camera)
    ConfigError("camera '" + wanted +
                "' has no extrinsics: the dataset gives no T_BS for it (its sensor.yaml) nor "
                "for cam0, so LiDAR points cannot be placed in its images");
  if (!intrinsics || !intrinsics->valid() || intrinsics->width <= 0 || intrinsics->height <= 0)
    ConfigError("camera '" + wanted +
                "' has no intrinsics with an image size (intrinsics and resolution of its "
                "sensor.yaml)");
  ProjectionLimits limits;
  limits.min_range_m = o.min_range_m;
  limits.max_range_m = o.max_range_m;
  limits.cell_px = o.occlusion_cell_px;
  limits.margin_m = o.occlusion_margin_m;
  limits.margin_rel = o.occlusion_margin_rel;
  std::unique_ptr<LabelSource> source = o.source == "classical"
                                            ? MakeClassicalLabeler(table, o.classical)
                                            : MakeImageLabelSource(table, o.label_accuracy);
  return std::make_unique<KeyframeLabeler>(*intrinsics, *T_body_camera, limits, std::move(source));
}

}  // namespace

SemanticMapper::SemanticMapper(const SemanticOptions& options,
                               const core::SensorRigCalibration& calibration,
                               core::LoggerPtr logger)
    : AnchoredMapper(std::move(logger)),
      options_(options),
      table_(LoadTable(options)),
      labeler_(MakeLabeler(options, table_, calibration, &camera_)),
      map_(options.voxel_size_m,
           options.fusion == "max_confidence" ? Fusion::kMaxConfidence : Fusion::kBayesian,
           LoadModel(options, table_), options.probability_floor, table_.none().value_or(-1)) {
  image_kind_ = labeler_->source().image_kind();
  for (const auto& name : options.fuel_classes)
    if (!table_.Find(name)) ConfigError("fuel class '" + name + "' is not in the class table");
}

void SemanticMapper::AddImage(const core::Measurement& image) {
  if (image_kind_ != core::KindOf(image)) {
    Warn("other_images", std::string("semantic: ") + core::KindOf(image) +
                             " images ignored: semantic.source " + options_.source +
                             " labels from " + image_kind_ + " images");
    return;
  }
  ++images_seen_;
  counts_.Set("images", static_cast<double>(images_seen_));
  images_.push_back(image);
  while (images_.size() > static_cast<std::size_t>(options_.image_buffer)) {
    images_.pop_front();
    counts_.Add("images_dropped");
  }
  Pair(false);
}

void SemanticMapper::AddKeyframeData(const core::KeyframeData& data) {
  auto points = CleanPoints(data);
  if (!points) return;
  Pending p;
  p.data = data;
  p.data.scan.reset();  // the points are all the labeler needs
  p.data.points_body.reset();
  p.points = std::move(*points);
  pending_.push_back(std::move(p));
  Pair(false);
}

void SemanticMapper::Flush() { Pair(true); }

void SemanticMapper::Pair(bool final) {
  const core::Timestamp offset = core::FromSeconds(options_.max_image_offset_s);
  while (!pending_.empty()) {
    const Pending& p = pending_.front();
    const core::Measurement* best = NearestImage(p.data.stamp_ns);
    const bool newer_came =
        !images_.empty() && core::StampOf(images_.back()) >= p.data.stamp_ns + offset;
    // Without images the keyframes would wait for ever: past a buffer's worth they go unlabeled.
    const bool waited_enough = pending_.size() > static_cast<std::size_t>(options_.image_buffer);
    if (!final && !newer_came && !waited_enough) break;
    LabelPending(p, best);
    const core::Timestamp done = p.data.stamp_ns;
    pending_.pop_front();
    // Images older than the next keyframe can still use are let go.
    const core::Timestamp keep_from =
        (pending_.empty() ? done : pending_.front().data.stamp_ns) - offset;
    while (!images_.empty() && core::StampOf(images_.front()) < keep_from) images_.pop_front();
  }
}

Eigen::Matrix3f SemanticMapper::UpRotation(const core::KeyframeData& data) {
  if (!data.gravity_aligned) {
    if (options_.source == "classical")
      Warn("not_gravity_aligned",
           "semantic: the world frame is not gravity-aligned (no IMU): the classical labeler's "
           "heights are along the body's z");
    return Eigen::Matrix3f::Identity();
  }
  std::optional<core::SE3> T = data.T_world_body_at_handover;
  if (!T)
    if (const core::KeyframePose* pose = PoseOf(data.keyframe_id)) T = pose->T_world_body;
  if (!T) return Eigen::Matrix3f::Identity();
  return T->rotation.toRotationMatrix().cast<float>();
}

void SemanticMapper::LabelPending(const Pending& p, const core::Measurement* image) {
  const std::string what = "semantic: keyframe " + std::to_string(p.data.keyframe_id) +
                           " (t=" + core::FormatSeconds(p.data.stamp_ns) + " s)";
  if (image == nullptr) {
    Warn("keyframes_without_image",
         what + " has no " + image_kind_ + " image within " +
             core::FormatDouble(options_.max_image_offset_s) +
             " s; not labeled (a missing frame; with none at all: dataset." +
             (image_kind_ == "label" ? "labels" : "color") + ": true reads them)");
    return;
  }
  LabeledPoints out;
  const LabelOutcome r = labeler_->Label(p.data, p.points, *image, UpRotation(p.data), &out);
  if (!r.problem.empty()) {
    Warn("frames_rejected", "semantic: " + r.problem + "; keyframe " +
                                std::to_string(p.data.keyframe_id) + " not labeled");
    return;
  }
  if (r.ids_outside > 0) {
    counts_.Add("frames_with_unknown_ids");
    const auto* labels = std::get_if<std::shared_ptr<const core::LabelImage>>(image);
    Warn("unknown_ids",
         "semantic: label frame " + (labels ? (*labels)->path + " " : std::string()) +
             "(t=" + core::FormatSeconds(core::StampOf(*image)) + " s) has " +
             std::to_string(r.ids_outside) +
             " labeled points with class ids outside the class table (" +
             std::to_string(table_.size()) + " classes); those points are not labeled");
  }
  counts_.Add("points_visible", static_cast<double>(r.visible));
  counts_.Add("points_labeled", static_cast<double>(r.labeled));
  labeled_[p.data.keyframe_id] = std::move(out);
  counts_.Set("keyframes_labeled", static_cast<double>(labeled_.size()));
}

const core::Measurement* SemanticMapper::NearestImage(core::Timestamp stamp) const {
  const core::Timestamp offset = core::FromSeconds(options_.max_image_offset_s);
  const core::Measurement* best = nullptr;
  core::Timestamp best_dt = offset + 1;
  for (const auto& image : images_) {
    const core::Timestamp dt = std::llabs(core::StampOf(image) - stamp);
    if (dt < best_dt) {
      best_dt = dt;
      best = &image;
    }
  }
  return best;
}

std::map<std::int64_t, LabeledPoints> SemanticMapper::LabelWaiting() {
  std::map<std::int64_t, LabeledPoints> out;
  for (const Pending& p : pending_) {
    const core::Measurement* image = NearestImage(p.data.stamp_ns);
    if (image == nullptr) continue;
    LabeledPoints labeled;
    if (labeler_->Label(p.data, p.points, *image, UpRotation(p.data), &labeled).problem.empty())
      out[p.data.keyframe_id] = std::move(labeled);
  }
  return out;
}

std::vector<SemanticVoxel> SemanticMapper::WorldVoxels(
    std::size_t* placed, const std::map<std::int64_t, LabeledPoints>* waiting) {
  map_.Clear();
  std::size_t n = 0, out_of_range = 0;
  const std::map<std::int64_t, LabeledPoints>* sets[] = {&labeled_, waiting};
  for (const auto* set : sets) {
    if (set == nullptr) continue;
    for (const auto& [id, kf] : *set) {
      const core::KeyframePose* pose = PoseOf(id);
      if (pose == nullptr) continue;
      const Eigen::Matrix3f R = pose->T_world_body.rotation.toRotationMatrix().cast<float>();
      const Eigen::Vector3f t = pose->T_world_body.translation.cast<float>();
      for (std::size_t i = 0; i < kf.points.size(); ++i)
        if (!map_.Insert(R * kf.points[i] + t, kf.labels[i], kf.confidences[i])) ++out_of_range;
      ++n;
    }
  }
  if (placed) *placed = n;
  if (out_of_range > 0)
    Warn("points_out_of_range",
         "semantic: " + std::to_string(out_of_range) +
             " labeled points lie more than 2^20 voxels from the world origin and are not in "
             "the map (a larger semantic.voxel_size_m reaches farther)");
  return map_.Voxels();
}

LayerOutput SemanticMapper::WriteLayers(const LayerContext& ctx) {
  // The keyframes still waiting for a nearer image are labeled with the nearest one there is,
  // for this write only: a snapshot while the data goes on must not change the final layers.
  const std::map<std::int64_t, LabeledPoints> waiting = LabelWaiting();
  std::size_t placed = 0;
  const std::vector<SemanticVoxel> voxels = WorldVoxels(&placed, &waiting);
  WarnUnplaced(labeled_.size() + waiting.size() - placed);
  counts_.Set("voxels", static_cast<double>(voxels.size()));
  counts_.Set("map_bytes", static_cast<double>(map_.MemoryBytes()));
  if (images_seen_ == 0)
    Warn("no_images", "semantic: no " + image_kind_ + " images reached the mapper (dataset." +
                          (image_kind_ == "label" ? "labels" : "color") + ": true reads mav0/" +
                          (image_kind_ == "label" ? "label0" : "color0") +
                          "); the semantic map is empty");
  LayerOutput out = WriteSemanticOutputs(ctx, options_, table_, voxels);
  out.mapper = name();
  out.figures.insert(out.figures.begin(),
                     {"keyframes", static_cast<double>(placed), "", "keyframes labeled"});
  out.rows.insert(out.rows.begin(), {"camera", camera_});
  return out;
}

}  // namespace fieldslam::mappers::semantic
