#pragma once
/// Stem-seeded region growing: the vegetation points are voxelised (segmentation.voxel_m), the
/// occupied voxels linked to those within neighbour_voxels steps (edge weight: the distance of
/// their centroids plus radial_penalty x the step's increase of the x-y distance from the stem
/// the front started at), and a multi-source Dijkstra from every stem's voxels gives each voxel
/// to the stem nearest along the graph, so two touching crowns split where their fronts meet
/// instead of along a straight line; the penalty keeps a front from running down the far side
/// of a neighbour's crown it entered where the two touch. A voxel farther (x-y) than max_radius_m
/// from the stem that reached it is not taken (nor grown through); voxels no stem reaches stay
/// unassigned.

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "mappers/vegetation/tree_options.hpp"
#include "mappers/vegetation/tree_stems.hpp"

namespace fieldslam::mappers::vegetation {

/// The stem index + 1 of every point (0: no tree).
std::vector<std::int32_t> GrowTrees(const std::vector<Eigen::Vector3f>& points,
                                    const std::vector<Stem>& stems,
                                    const SegmentationOptions& options);

}  // namespace fieldslam::mappers::vegetation
