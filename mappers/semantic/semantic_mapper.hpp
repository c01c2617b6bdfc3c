#pragma once
/// The semantic mapper (fire-mitigation paper: image labels on LiDAR points fused in a voxel
/// map so a ground robot knows where the fuel is). Camera images (label images, or colour
/// images for the classical labeler) arrive as a stream; each keyframe's scan is paired with
/// the image nearest its stamp (within max_image_offset_s; a keyframe waits until no nearer
/// image can come), labeled (keyframe_labeler.hpp), and its labeled points kept in the
/// keyframe's body frame. WriteLayers places every keyframe's points with its newest pose and
/// fuses them into a fresh voxel map, so a revision re-places the labels instead of smearing
/// them. Outputs: semantic_voxels.ply (class and class colour per voxel), semantic_classes.csv
/// (voxels, area, volume per class), semantic_fuel_density.png (+ .tif when georeferenced).

#include <deque>
#include <map>
#include <memory>
#include <optional>

#include "core/calibration.hpp"
#include "mappers/anchored_mapper.hpp"
#include "mappers/mapper_registry.hpp"
#include "mappers/semantic/class_table.hpp"
#include "mappers/semantic/keyframe_labeler.hpp"
#include "mappers/semantic/semantic_options.hpp"
#include "mappers/semantic/semantic_voxel_map.hpp"

namespace fieldslam::mappers::semantic {

/// The semantic mapper.
class SemanticMapper final : public AnchoredMapper {
 public:
  /// Throws core::Error kConfig for bad options or a camera without extrinsics or intrinsics
  /// in `calibration`; kNotFound / kInput (naming file:line) for a bad class table.
  SemanticMapper(const SemanticOptions& options, const core::SensorRigCalibration& calibration,
                 core::LoggerPtr logger);
  std::string name() const override { return "semantic"; }
  bool WantsImages() const override { return true; }
  void AddImage(const core::Measurement& image) override;
  void AddKeyframeData(const core::KeyframeData& data) override;
  LayerOutput WriteLayers(const LayerContext& ctx) override;

  /// Pairs the keyframes still waiting with the images there are, for good (the end of the
  /// data; WriteLayers labels them for its own write only).
  void Flush();
  /// The voxels placed with the newest poses (world frame), with the keyframes labeled for
  /// good and `waiting` ones; `placed` counts the keyframes.
  std::vector<SemanticVoxel> WorldVoxels(
      std::size_t* placed = nullptr,
      const std::map<std::int64_t, LabeledPoints>* waiting = nullptr);
  /// Keyframes with labeled points.
  std::size_t labeled_keyframes() const { return labeled_.size(); }
  const ClassTable& classes() const { return table_; }
  /// The voxel map (bytes, for diagnostics and benchmarks).
  const SemanticVoxelMap& map() const { return map_; }

 private:
  struct Pending {
    core::KeyframeData data;
    std::vector<Eigen::Vector3f> points;
  };
  void Pair(bool final);
  const core::Measurement* NearestImage(core::Timestamp stamp) const;
  std::map<std::int64_t, LabeledPoints> LabelWaiting();
  void LabelPending(const Pending& p, const core::Measurement* image);
  Eigen::Matrix3f UpRotation(const core::KeyframeData& data);

  SemanticOptions options_;
  ClassTable table_;
  std::string camera_;
  std::string image_kind_;
  std::unique_ptr<KeyframeLabeler> labeler_;
  SemanticVoxelMap map_;
  std::deque<core::Measurement> images_;
  std::deque<Pending> pending_;
  std::map<std::int64_t, LabeledPoints> labeled_;
  std::uint64_t images_seen_ = 0;
};

/// The semantic mapper as a module (registered in mappers/mapper_registry.cpp).
MapperModule Module();

}  // namespace fieldslam::mappers::semantic
