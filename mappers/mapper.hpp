#pragma once
/// The interface every mapper implements: a PoseBus subscriber fed keyframe-anchored data.
///
/// A mapper receives each keyframe's data (core/keyframe_data.hpp: the deskewed scan in the
/// body frame, with the keyframe id) and the newest revision of every keyframe's pose (from
/// the estimator's core::PoseBus, through a PoseSubscription the MapperHost polls). It keeps
/// its data per keyframe in that keyframe's body frame; nothing it stores is in world
/// coordinates until WriteLayers places it with the newest poses, so a revision (a loop
/// closure, a GNSS correction, the final batch) re-places what it stored instead of smearing
/// it (what a mapper derived from a keyframe's data at the pose it had then stays derived).
/// A mapper is called from one thread at a time (the MapperHost's), never the estimator's.

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "core/counters.hpp"
#include "core/geodesy.hpp"
#include "core/keyframe_data.hpp"
#include "core/logger.hpp"
#include "core/measurements.hpp"
#include "core/pose_bus.hpp"
#include "core/se3.hpp"

namespace fieldslam::mappers {

/// Where the layers are written and how they are georeferenced.
struct LayerContext {
  std::string out_dir;  ///< Output folder (exists).
  /// WGS84 origin of the geo-frame when the run is georeferenced (GeoJSON in WGS84).
  std::optional<core::Geodetic> geo_origin;
  core::SE3 T_geo_world;  ///< World to geo-frame (ENU at geo_origin), when georeferenced.
};

/// One figure of a layer, for the run's summary and report.
struct LayerFigure {
  std::string key;     ///< Machine name ("mean_width_m").
  double value = 0.0;  ///< Value in `unit`.
  std::string unit;    ///< "m", "", "%".
  std::string label;   ///< Human label ("mean water width").
};

/// What one mapper wrote.
struct LayerOutput {
  std::string mapper;                ///< Mapper name.
  std::vector<std::string> files;    ///< Paths written.
  std::vector<LayerFigure> figures;  ///< The layer's figures.
  /// Further rows of the layer's report section (label, text), e.g. a table per class.
  std::vector<std::pair<std::string, std::string>> rows;
};

/// A named mapper.
class Mapper {
 public:
  virtual ~Mapper() = default;
  /// The registered name ("point_map", "water").
  virtual std::string name() const = 0;
  /// Takes one keyframe's data; bad data (no points, NaN points) is warned about and skipped.
  virtual void AddKeyframeData(const core::KeyframeData& data) = 0;
  /// True when the mapper takes camera images (AddImage); the host passes none otherwise.
  virtual bool WantsImages() const { return false; }
  /// Takes one camera image (a LabelImage or ColorImage measurement), in the order pushed;
  /// the keyframe data of the image's time may come before or after it.
  virtual void AddImage(const core::Measurement& image) { (void)image; }
  /// Takes the newest revisions of keyframe poses (any order, any subset).
  virtual void UpdatePoses(const std::vector<core::KeyframePose>& poses) = 0;
  /// Does the work that can be done now (called after each round of data and poses).
  virtual void Process() {}
  /// Places everything with the newest poses and writes the layer files into ctx.out_dir.
  virtual LayerOutput WriteLayers(const LayerContext& ctx) = 0;
  /// Counters for diagnostics.json.
  virtual core::Counters Diagnostics() const { return {}; }
};

}  // namespace fieldslam::mappers
