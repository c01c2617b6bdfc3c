#pragma once
/// Sonar ranges to points for the plant stage: the 15 deg cone model of an ultrasonic ranger
/// that reports the nearest return inside its cone (the simulator's field world writes such a
/// sensor on a gantry, mav0/sonar0).
///
/// A reading at range r says: some surface lies at distance r inside the cone, and none nearer.
/// So the echo is somewhere on the spherical cap of radius r; the cap is sampled (cap_rings
/// rings of 6k samples around the beam axis) and a sample is carved away when it lies inside
/// the free space of another reading (inside that reading's cone and nearer than its range by
/// more than carve_tolerance_m): arc carving (Choset and Nagatani's arc transversal median is
/// the 2-D relative; here in 3-D over all readings). What survives lies on the surface the
/// readings saw; placing every echo on the beam axis instead widens each plant by the cone's
/// footprint radius (r tan 7.5 deg, 2.6 cm at 0.2 m) and closes the gaps between plants.
/// Carving looks for the other readings around a sample by their sensor positions projected
/// along the mean beam axis; it is skipped (a warning) when the beams differ from their mean
/// by more than 10 deg (not a gantry scan). A reading without an echo carves up to the longest
/// valid range of the scan.

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "core/geodesy.hpp"
#include "core/logger.hpp"
#include "core/measurements.hpp"
#include "core/se3.hpp"
#include "mappers/vegetation/plant_options.hpp"

namespace fieldslam::mappers::vegetation {

/// One reading with the sensor's pose (beam along the sensor's +x axis).
struct SonarReadingPose {
  core::SonarRange reading;  ///< The range reading.
  core::SE3 T_world_sonar;   ///< Sensor pose at the reading's time.
};

/// Points of a sonar scan with its diagnostics.
struct SonarCloud {
  std::vector<Eigen::Vector3d> points;  ///< Surviving cap samples, world frame, m.
  std::size_t readings = 0;             ///< Readings given.
  std::size_t valid = 0;                ///< Readings with an echo.
  std::size_t samples = 0;              ///< Cap samples made.
  std::size_t carved = 0;               ///< Cap samples carved away.
  bool carving = false;                 ///< Carving ran.
};

/// The cone model above on readings with their poses.
SonarCloud SonarConePoints(const std::vector<SonarReadingPose>& readings,
                           const PlantSonarOptions& options, core::Logger& logger);

/// The sonar scan of a dataset (mav0/sonar0, io/sonar_stream.hpp) as points in the world
/// frame: each reading's sensor pose is the body pose at its stamp interpolated in
/// `trajectory` (a TUM, KITTI or EuRoC file, e.g. a run's trajectory; "" = the dataset's
/// ground truth) times T_body_sonar of sonar0/sensor.yaml. Readings outside the trajectory's
/// time span are skipped with one warning. Throws kNotFound when the dataset has no sonar0 or
/// no ground truth is found for "", kInput naming file:line for bad rows.
std::vector<Eigen::Vector3d> SonarPoints(const std::string& dataset_dir,
                                         const std::string& trajectory, const PlantOptions& options,
                                         core::Logger& logger);

/// The WGS84 origin of a simulated dataset's ENU world frame (ground_truth/world.yaml), or
/// nullopt when the dataset has none (not simulated, or not readable).
std::optional<core::Geodetic> DatasetEnuOrigin(const std::string& dataset_dir);

}  // namespace fieldslam::mappers::vegetation
