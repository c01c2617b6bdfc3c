#pragma once
/// Splits a Euclidean cluster of plant points into plants by the persistence of its height
/// peaks (not in the paper). Neighbouring plants whose canopies come closer than the clustering
/// gap, or that a sonar's cone joins (its nearest return fills gaps narrower than the cone's
/// footprint, plant_sonar.hpp), form one cluster with one height peak per plant and a saddle
/// between them. The cluster's top surface is rasterized (the highest point per cell) and
/// flooded from the top down (union-find over 8-connected cells): where two basins meet, the
/// lower peak stays a plant of its own when it rises above the meeting height by at least
/// min(min_persistence_m, persistence_fraction x its own height), else it joins the higher one
/// (0-dimensional topological persistence, Edelsbrunner et al. 2002; the fraction lets a low
/// weed beside a tall crop stand apart). Every point goes with its cell. Heights are above the
/// ground.
///
/// A low plant under a tall one's side has no peak of its own in that surface: a thin crop's top
/// falls straight onto a weed's flat canopy beside it, so the weed's top is only a shoulder of the
/// crop's basin. SplitAtJumps then cuts each part at the jump edges of its top surface (the depth
/// discontinuities of range-image segmentation): cells joined to their 8-neighbours whose tops
/// differ by at most `max_jump_m` form terraces; a terrace other than the one holding the summit
/// is a plant of its own when it has a core cell (all 8 neighbours on the terrace: a surface at
/// least three cells wide, which a plant's rim or steep flank, one cell wide, is not); every other
/// cell stays with the summit.

#include <Eigen/Core>
#include <vector>

namespace fieldslam::mappers::vegetation {

/// Groups of indices into `xy` / `height` (equal lengths), one per plant, largest peak first.
/// `min_persistence_m` <= 0 or fewer than two cells: one group of everything.
std::vector<std::vector<int>> SplitByPeaks(const std::vector<Eigen::Vector2d>& xy,
                                           const std::vector<double>& height, double cell_m,
                                           double min_persistence_m, double persistence_fraction);

/// Groups of indices into `xy` / `height`: the summit's terrace with every cell not on a cored
/// terrace first, then one per cored terrace (see above). `max_jump_m` <= 0, fewer than 9 cells
/// or no cored terrace beside the summit's: one group of everything.
std::vector<std::vector<int>> SplitAtJumps(const std::vector<Eigen::Vector2d>& xy,
                                           const std::vector<double>& height, double cell_m,
                                           double max_jump_m);

}  // namespace fieldslam::mappers::vegetation
