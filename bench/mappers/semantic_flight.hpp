#pragma once
/// The simulated forest flight the semantic benches time: every VLP-16 scan (body frame, not
/// deskewed) paired with the label image (mav0/label0) and, when written, the colour image
/// (mav0/color0) of its stamp, placed with the ground-truth pose; and the labelers the semantic
/// mapper builds from the dataset's calibration with the default `semantic:` options.
///
/// The flight: FIELDSLAM_SEMANTIC_BENCH_DATASET names an existing dataset folder (written by
/// `fieldslam simulate`); otherwise the bench simulates configs/sim_forest.yaml for 10 s with
/// colour images (seed 1) into a temporary folder once per process (about 60 s on this machine).

#include <memory>
#include <string>
#include <vector>

#include "core/calibration.hpp"
#include "core/keyframe_data.hpp"
#include "core/measurements.hpp"
#include "core/se3.hpp"
#include "mappers/semantic/class_table.hpp"
#include "mappers/semantic/keyframe_labeler.hpp"
#include "mappers/semantic/semantic_options.hpp"

namespace fieldslam::bench {

/// One scan with its images and pose.
struct SemanticPair {
  core::KeyframeData data;  ///< points_body set (T_body_lidar applied), stamp, T_body_lidar.
  core::SE3 T_world_body;   ///< Ground truth at the scan stamp.
  core::Measurement label;  ///< LabelImage of the scan's stamp.
  core::Measurement color;  ///< ColorImage of the scan's stamp (null pointer when absent).
  bool has_color = false;   ///< A colour image was found.
};

/// The flight.
struct SemanticFlight {
  std::string dir;                         ///< Dataset folder.
  core::SensorRigCalibration calibration;  ///< From the dataset's sensor.yaml files.
  std::vector<SemanticPair> pairs;         ///< Scans that have a label image, in time order.
  mappers::semantic::ClassTable table = mappers::semantic::ClassTable::Default();
  mappers::semantic::SemanticOptions options;  ///< Defaults (voxel 0.05 m, Bayesian, 0.8).
};

/// Loads (simulating first when needed) the flight once per process.
const SemanticFlight& Flight();

/// The labeler of `source` ("labels" or "classical") as the semantic mapper builds it.
std::unique_ptr<mappers::semantic::KeyframeLabeler> MakeLabeler(const SemanticFlight& flight,
                                                                const std::string& source);

}  // namespace fieldslam::bench
