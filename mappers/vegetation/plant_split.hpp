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

#include <Eigen/Core>
#include <vector>

namespace fieldslam::mappers::vegetation {

/// Groups of indices into `xy` / `height` (equal lengths), one per plant, largest peak first.
/// `min_persistence_m` <= 0 or fewer than two cells: one group of everything.
std::vector<std::vector<int>> SplitByPeaks(const std::vector<Eigen::Vector2d>& xy,
                                           const std::vector<double>& height, double cell_m,
                                           double min_persistence_m, double persistence_fraction);

}  // namespace fieldslam::mappers::vegetation
