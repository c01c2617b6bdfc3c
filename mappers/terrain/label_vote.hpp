#pragma once
/// The neighbourhood class vote after the cloth (terrain.vote, not in the CSF paper): each pass
/// counts, for every point, the non-ground fraction of the points within a 3-D radius (itself
/// included) and flips ground to non-ground at or above `to_non_ground`, non-ground to ground at
/// or below `to_ground`, all points of a pass against the previous pass's classes.

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "mappers/terrain/terrain_options.hpp"

namespace fieldslam::mappers::terrain {

/// How many points the vote changed.
struct VoteResult {
  std::size_t to_non_ground = 0;  ///< Ground points made non-ground (all passes).
  std::size_t to_ground = 0;      ///< Non-ground points made ground (all passes).
};

/// Votes on `ground` (1 per ground point, same order as `points`) in place; nothing when
/// options.radius_m is 0.
VoteResult VoteClasses(const std::vector<Eigen::Vector3f>& points,
                       std::vector<std::uint8_t>& ground, const VoteOptions& options);

}  // namespace fieldslam::mappers::terrain
