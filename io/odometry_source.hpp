#pragma once
/// Odometry datasets: another system's trajectory used as a sensor (a recorded ORB-SLAM,
/// VINS or wheel-odometry run), optionally with a GNSS log, so the odometry + GNSS fusion runs
/// as a dataset (`dataset.format: odometry`).
///
/// Files (relative paths are taken from the dataset folder):
///   - `odometry.trajectory`: TUM (8 columns), KITTI poses (12 columns; stamps from
///     `odometry.times`, one per line in s, as KITTI's times.txt) or an EuRoC/ASL csv; yielded
///     as core::OdometryPose in file order (rows must be time ordered: a backward or duplicated
///     stamp skips its row with a warning naming file:line);
///   - `odometry.gnss`: a local position log (io/position_log.hpp: time, x, y, z) or an ASL
///     GNSS csv (`#timestamp [ns],latitude,...`, the simulator's gnss0/data.csv). Empty: the
///     folder's gnss0/data.csv or mav0/gnss0/data.csv, else its only .txt/.csv file whose first
///     row names time, x, y and z columns, else none (odometry only).
///   - `odometry.gnss_clock`: `same` (the log's stamps are on the odometry's clock) or
///     `first_pose` (shifted so that the first fix has the first pose's stamp: a receiver clock
///     that starts with the recording; the GNSS frontend estimates what remains, see
///     gnss.estimate_time_offset).
/// A KITTI ground truth (dataset.ground_truth) of such a dataset is stamped by
/// `odometry.times` (the same frames).

#include <memory>
#include <string>

#include "core/logger.hpp"
#include "io/measurement_source.hpp"

namespace fieldslam::io {

/// Options of an odometry dataset (the `dataset.odometry:` section).
struct OdometryDatasetOptions {
  std::string trajectory;           ///< Trajectory file (TUM, KITTI, EuRoC csv).
  std::string times;                ///< KITTI poses: stamps file (s, one per line).
  std::string gnss;                 ///< GNSS log; empty = found in the folder (or none).
  std::string gnss_clock = "same";  ///< "same" or "first_pose".
  bool gnss_enabled = true;         ///< Yield the GNSS fixes.
  double start_s = 0.0;             ///< Time window start after the first stamp, s.
  double duration_s = 0.0;          ///< Time window length, s (0: to the end).
};

/// The files an odometry dataset is made of, resolved.
struct OdometryDatasetLayout {
  std::string folder;             ///< The dataset folder.
  std::string trajectory;         ///< Trajectory file.
  std::string trajectory_format;  ///< "tum", "kitti" or "euroc".
  std::string times;              ///< KITTI stamps file, or empty.
  std::string gnss;               ///< GNSS file, or empty.
  std::string gnss_format;        ///< "position_log" or "asl", or empty.
};

/// Resolves and checks the files. Throws kConfig naming dataset.odometry.trajectory when it is
/// not set, kNotFound naming a missing file, kInput when a file is of no known layout.
OdometryDatasetLayout FindOdometryLayout(const std::string& folder,
                                         const OdometryDatasetOptions& options);

/// Rows of the trajectory file and fixes of the GNSS file, without streaming them.
std::size_t CountOdometryPoses(const OdometryDatasetLayout& layout);

/// Opens the dataset as one time-ordered stream of OdometryPoses and GnssFixes.
std::unique_ptr<MeasurementSource> OpenOdometryDataset(const OdometryDatasetLayout& layout,
                                                       const OdometryDatasetOptions& options,
                                                       core::LoggerPtr logger);

}  // namespace fieldslam::io
