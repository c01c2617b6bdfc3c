#pragma once
/// The image files a semantic mapper reads (PNG, JPEG, ... through OpenCV imgcodecs):
///   - class-label images: 8-bit single channel, pixel = class id (as a segmentation network or
///     the simulator's mav0/label0/ writes them); a 16-bit or multi-channel file is rejected, not
///     converted, since converting would change class ids;
///   - colour images: 8-bit, 3 channels (a 4th, alpha, is dropped; a grey file is rejected),
///     returned in R, G, B order (OpenCV decodes B, G, R).
/// Both throw core::Error naming the file: kNotFound when it is missing, kInput when it cannot
/// be decoded or has the wrong depth or channel count. Callers reading a stream of frames catch
/// it, warn and skip the frame.

#include <string>

#include "core/measurements.hpp"

namespace fieldslam::io {

/// Reads a class-label image; `stamp_ns` and `path` of the result are set from the arguments.
core::LabelImage ReadLabelImage(const std::string& path, core::Timestamp stamp_ns = 0);

/// Reads a colour image as RGB bytes; `stamp_ns` and `path` of the result are set from the
/// arguments.
core::ColorImage ReadColorImage(const std::string& path, core::Timestamp stamp_ns = 0);

}  // namespace fieldslam::io
