#pragma once
/// Writers of the dataset's text files: EuRoC-style data.csv and sensor.yaml, ground truth.

#include <string>
#include <utility>
#include <vector>

#include "core/geodesy.hpp"
#include "core/se3.hpp"
#include "sim/gnss_model.hpp"
#include "sim/imu_model.hpp"
#include "sim/scene.hpp"
#include "sim/sim_options.hpp"
#include "sim/trajectory.hpp"

namespace fieldslam::sim {

/// A number as shortest round-trip text ("0.1", "1e-05").
std::string Num(double v);
/// The EuRoC `T_BS` block (4x4 row-major) of a transform.
std::string TbsYaml(const core::SE3& T_body_sensor);
/// Writes mav0/imu0/data.csv and sensor.yaml.
void WriteImu(const std::string& dir, const ImuOptions& options, const ImuLog& log);
/// Writes mav0/gnss0/data.csv and sensor.yaml.
void WriteGnss(const std::string& dir, const GnssOptions& options,
               const std::vector<GnssSimFix>& fixes);
/// Writes groundtruth.tum, mav0/state_groundtruth_estimate0/data.csv and the scene's layers
/// under ground_truth/ (plus world.yaml and classes.csv); returns the number of poses.
std::size_t WriteGroundTruth(const std::string& dir, const SimOptions& options,
                             const Trajectory& trajectory, const ImuLog& imu, const Scene& scene,
                             const core::LocalEnuFrame& enu);
/// Writes a `#timestamp [ns],filename` index of (stamp, file name) rows.
void WriteFileIndex(const std::string& path,
                    const std::vector<std::pair<std::int64_t, std::string>>& rows);
/// Removes the rows a sensor outage left empty (no file name) from an index.
void DropOutageRows(std::vector<std::pair<std::int64_t, std::string>>* rows);

}  // namespace fieldslam::sim
