#pragma once
/// The LiDAR, GNSS, class-label and colour-image sensors of ASL-style datasets (the simulator
/// writes them; EuRoC has none):
///   <lidar>/data.csv  `#timestamp [ns],filename`, scans in <lidar>/data/ (.pcd, .ply or .bin);
///   <labels>/data.csv `#timestamp [ns],filename`, 8-bit single-channel PNGs in <labels>/data/,
///                     pixel = class id (mav0/label0/; io/semantic_image_io.hpp);
///   <color>/data.csv  `#timestamp [ns],filename`, 8-bit colour PNGs in <color>/data/
///                     (mav0/color0/), yielded as RGB bytes;
///   <gnss>/data.csv   `#timestamp [ns],latitude [deg],longitude [deg],altitude [m],
///                      horizontal_accuracy [m],vertical_accuracy [m][,num_satellites]`.
/// Stamps follow io/stamp_checker.hpp. A scan file that is missing or malformed skips that scan
/// with a warning naming the file (the run goes on). A scan's stamp is its row's stamp; per-point
/// times in the file that are offsets from it (|t| < 1 s, as the simulator writes) stay offsets
/// from it.
/// A label or colour image that is missing, unreadable, corrupt or of the wrong depth or channel
/// count skips that frame with a warning naming the file and the stamp (the run goes on).
/// A GNSS row with NaN/inf values or a negative accuracy is skipped with a warning naming
/// file:line; a row with missing columns or a non-number throws kInput naming file:line.

#include <memory>
#include <string>

#include "core/logger.hpp"
#include "io/merged_source.hpp"

namespace fieldslam::io {

/// The scans listed in a LiDAR data.csv, loaded one at a time from `data_dir`.
std::unique_ptr<StampedStream> OpenAslLidarStream(const std::string& csv_path,
                                                  const std::string& data_dir,
                                                  core::LoggerPtr logger);

/// The fixes of a GNSS data.csv.
std::unique_ptr<StampedStream> OpenAslGnssStream(const std::string& csv_path,
                                                 core::LoggerPtr logger);

/// The class-label images (core::LabelImage) listed in a data.csv, loaded one at a time from
/// `data_dir`. With `decode_images` false the frames carry the stamp and path only (empty
/// labels; the file is not opened).
std::unique_ptr<StampedStream> OpenAslLabelStream(const std::string& csv_path,
                                                  const std::string& data_dir, bool decode_images,
                                                  core::LoggerPtr logger);

/// The colour images (core::ColorImage, RGB) listed in a data.csv, loaded one at a time from
/// `data_dir`. With `decode_images` false the frames carry the stamp and path only (empty rgb).
std::unique_ptr<StampedStream> OpenAslColorStream(const std::string& csv_path,
                                                  const std::string& data_dir, bool decode_images,
                                                  core::LoggerPtr logger);

}  // namespace fieldslam::io
