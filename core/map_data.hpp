#pragma once
/// A saved map as the estimator and its frontends see it in localization-only mode
/// (`estimator.mode: localize`): the keyframes' poses in the map's world frame, the
/// georeference, and the sections the frontends wrote (Frontend::MapSections: the LiDAR's
/// keyframe scans, ...) for their LoadMap. Read from a `.fsmap` file by io/map_file.hpp.

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "core/geodesy.hpp"
#include "core/se3.hpp"
#include "core/time.hpp"

namespace fieldslam::core {

/// One keyframe of the map.
struct MapKeyframePose {
  Timestamp stamp_ns = 0;  ///< Its stamp in the mapping run, ns (the frontends' sections' key).
  SE3 T_world_body;        ///< Its pose in the map's world frame.
};

/// The map to localize against.
struct LocalizationMap {
  std::string name;                        ///< Where it was read from (for messages).
  std::vector<MapKeyframePose> keyframes;  ///< Oldest first.
  std::optional<Geodetic> geo_origin;      ///< WGS84 origin of the ENU geo-frame, if georeferenced.
  std::optional<SE3> T_geo_world;          ///< The map's world in that ENU frame.
  /// The frontends' sections by name, byte for byte.
  std::map<std::string, std::string> sections;
};

}  // namespace fieldslam::core
