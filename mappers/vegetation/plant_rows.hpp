#pragma once
/// Crop rows of the plant stage: straight lines along PlantRowOptions::direction_deg, given as
/// offsets across the rows or estimated from the plants' positions (the densest narrow bands of
/// the across-row coordinate: crops stand in rows, weeds anywhere). A plant within half_width_m
/// of a row line is a crop of that row, any other a weed.

#include <Eigen/Core>
#include <vector>

#include "mappers/vegetation/plant_options.hpp"

namespace fieldslam::mappers::vegetation {

/// One crop row.
struct PlantRow {
  double offset_m = 0.0;  ///< Offset of the row line across the rows, m.
  double start_m = 0.0;   ///< Smallest along-row coordinate of its crops, m.
  double end_m = 0.0;     ///< Largest along-row coordinate of its crops, m.
  int crops = 0;          ///< Crops assigned to it.
  bool estimated = true;  ///< Estimated from the plants (false: from the config).
};

/// (along, across) of an x-y position for rows along `direction_deg`.
Eigen::Vector2d AlongAcross(const Eigen::Vector2d& xy, double direction_deg);
/// The x-y position of (along, across); inverse of AlongAcross.
Eigen::Vector2d FromAlongAcross(const Eigen::Vector2d& along_across, double direction_deg);

/// Row lines from the options (offsets_m) or estimated from `xy`, ordered by offset, with the
/// row index of every position in `row_of` (-1: a weed) and its distance to the nearest row
/// line in `distance_m`. Rows without a crop are dropped. No positions: no rows.
std::vector<PlantRow> FindRows(const std::vector<Eigen::Vector2d>& xy,
                               const PlantRowOptions& options, std::vector<int>* row_of,
                               std::vector<double>* distance_m);

}  // namespace fieldslam::mappers::vegetation
