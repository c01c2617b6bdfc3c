#pragma once
/// The water layer as a mapper: each keyframe's deskewed scan is analysed in its
/// gravity-aligned frame G (water_analysis.hpp: noise filter, water plane, floating obstacles,
/// target point, one cross-section ahead of the sensor) as soon as its pose is known, and the
/// results are stored in the keyframe's body frame. Layer() places them with the newest poses:
/// the classified points, the targets smoothed into the path (RANSAC), the width/height
/// profile every profile_step_m along the path (the sections of the keyframes nearest each
/// sample), the floating obstacles (clusters) and the control inputs. WriteLayers writes them
/// (water_outputs.hpp).

#include <cstdint>
#include <deque>
#include <map>
#include <optional>
#include <vector>

#include "mappers/anchored_mapper.hpp"
#include "mappers/mapper_registry.hpp"
#include "mappers/water/water_analysis.hpp"
#include "mappers/water/water_options.hpp"

namespace fieldslam::mappers::water {

/// `water:` section: the method's options plus where the mapper measures sections.
struct WaterLayerOptions {
  WaterOptions method;            ///< The paper's parameters and the geometry's.
  double section_ahead_m = 0.0;   ///< Each keyframe's cross-section this far ahead, m.
  double section_radius_m = 2.0;  ///< Sections within this of a profile sample make it, m.

  void Visit(core::ConfigVisitor& v) {
    method.Visit(v);
    v.Field("section_ahead_m", section_ahead_m,
            core::Spec("m",
                       "each keyframe measures one cross-section this far ahead of the "
                       "body along its heading (0: beside it, where the tilted sensor "
                       "still sees the bank tops)")
                .Min(0.0));
    v.Field("section_radius_m", section_radius_m,
            core::Spec("m",
                       "a profile sample combines (median) the keyframe sections "
                       "measured within this distance of it")
                .Min(0.1));
  }
};

/// One sample of the width/height profile.
struct ProfileSample {
  double chainage_m = 0.0;                               ///< Distance along the path, m.
  Eigen::Vector3d center = Eigen::Vector3d::Zero();      ///< Path point, world, m.
  Eigen::Vector2d direction = Eigen::Vector2d::UnitX();  ///< Path direction (unit, world xy).
  CrossSection section;  ///< Combined section there (invalid when no keyframe measured it).
  int sections = 0;      ///< Keyframe sections combined.
};

/// The water layer placed in the world frame.
struct WaterLayer {
  std::vector<Eigen::Vector3d> points;      ///< Classified points (decimated 'other'), world, m.
  std::vector<WaterClass> classes;          ///< One per point.
  std::vector<TimedTarget> targets;         ///< Target point per keyframe that had one.
  PathResult path;                          ///< Smoothed path and control inputs (per target).
  std::vector<ProfileSample> profile;       ///< Width/height every profile_step_m along the path.
  std::vector<FloatingObstacle> obstacles;  ///< Floating obstacles (wet stretches).
  std::size_t keyframes_analysed = 0;       ///< Keyframes with an analysis.
  std::size_t keyframes_usable = 0;         ///< ... that found water or a dry bed.
  std::size_t keyframes_dry = 0;            ///< ... that found a dry bed.
};

/// The water-layer mapper.
class WaterMapper final : public AnchoredMapper {
 public:
  WaterMapper(const WaterLayerOptions& options, core::LoggerPtr logger);
  std::string name() const override { return "water"; }
  void AddKeyframeData(const core::KeyframeData& data) override;
  /// Analyses the keyframes whose pose is known, oldest first.
  void Process() override;
  LayerOutput WriteLayers(const LayerContext& ctx) override;

  /// Everything placed with the newest poses (analyses what is still waiting first).
  WaterLayer Layer();

 private:
  struct Keyframe {
    core::Timestamp stamp_ns = 0;
    std::vector<Eigen::Vector3f> points;  // body frame; after the analysis only those kept
    std::vector<WaterClass> classes;      // per kept point (after the analysis)
    bool analysed = false;
    bool usable = false;
    bool dry = false;
    Eigen::Vector3d plane_point = Eigen::Vector3d::Zero();    // body frame
    Eigen::Vector3d plane_normal = Eigen::Vector3d::UnitZ();  // body frame
    std::optional<Eigen::Vector3d> target;                    // body frame
    std::optional<CrossSection> section;  // as measured in G; its edges placed below
    Eigen::Vector3d left_edge = Eigen::Vector3d::Zero();       // body frame
    Eigen::Vector3d right_edge = Eigen::Vector3d::Zero();      // body frame
    Eigen::Vector3d section_center = Eigen::Vector3d::Zero();  // body frame
  };

  void Analyse(Keyframe& kf, const core::KeyframePose& pose);
  // Rotation world <- G: yaw of the recent motion (else of the body's x axis).
  Eigen::Matrix3d HeadingFrame(const core::KeyframePose& pose) const;
  void MeasureAhead(Keyframe& kf, const std::vector<Eigen::Vector3f>& points_G,
                    const ScanAnalysis& a, const Eigen::Matrix3d& R_body_G);
  void Decimate(Keyframe& kf, const ScanAnalysis& a) const;
  std::vector<ProfileSample> Profile(const PathResult& path) const;
  // The median of the keyframe sections near `center` (path `direction` there); `count` gets
  // how many.
  CrossSection Combine(const Eigen::Vector3d& center, const Eigen::Vector2d& direction,
                       int* count) const;

  WaterLayerOptions options_;
  std::map<std::int64_t, Keyframe> keyframes_;
  std::deque<Eigen::Vector3d> recent_positions_;  // of analysed keyframes, world
  std::optional<double> water_z_world_;           // last wet water level, world
  bool warned_not_aligned_ = false;
};

/// The water mapper as a module: name, config sections, factory (registered in
/// mappers/mapper_registry.cpp).
MapperModule Module();

}  // namespace fieldslam::mappers::water
