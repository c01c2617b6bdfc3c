#include "io/semantic_image_io.hpp"

#include <cstring>
#include <exception>
#include <filesystem>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <system_error>

#include "core/error.hpp"

namespace fieldslam::io {
namespace {

// Decodes `path` with `flags`; throws kNotFound when the file is missing, kInput when OpenCV
// cannot decode it.
cv::Mat Decode(const std::string& path, int flags) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) {
    core::ThrowNotFound(path, "image file does not exist");
  }
  cv::Mat mat;
  try {
    mat = cv::imread(path, flags);
  } catch (const std::exception& e) {
    core::ThrowInput(path, std::nullopt, std::string("unreadable or corrupt image: ") + e.what());
  }
  if (mat.empty()) core::ThrowInput(path, std::nullopt, "unreadable or corrupt image");
  return mat;
}

std::string DepthName(int depth) {
  switch (depth) {
    case CV_8U:
      return "8-bit";
    case CV_8S:
      return "signed 8-bit";
    case CV_16U:
      return "16-bit";
    case CV_16S:
      return "signed 16-bit";
    case CV_32S:
      return "32-bit";
    case CV_32F:
      return "float";
    default:
      return "64-bit";
  }
}

std::string Describe(const cv::Mat& mat) {
  return DepthName(mat.depth()) + " " + std::to_string(mat.channels()) + "-channel";
}

}  // namespace

core::LabelImage ReadLabelImage(const std::string& path, core::Timestamp stamp_ns) {
  const cv::Mat mat = Decode(path, cv::IMREAD_UNCHANGED);
  if (mat.type() != CV_8UC1) {
    core::ThrowInput(path, std::nullopt,
                     "label image is " + Describe(mat) +
                         "; expected 8-bit single channel (one class id per pixel)");
  }
  core::LabelImage image;
  image.stamp_ns = stamp_ns;
  image.path = path;
  image.labels.width = mat.cols;
  image.labels.height = mat.rows;
  const auto cols = static_cast<std::size_t>(mat.cols);
  image.labels.pixels.resize(cols * static_cast<std::size_t>(mat.rows));
  for (int r = 0; r < mat.rows; ++r) {
    std::memcpy(image.labels.pixels.data() + static_cast<std::size_t>(r) * cols,
                mat.ptr<std::uint8_t>(r), cols);
  }
  return image;
}

core::ColorImage ReadColorImage(const std::string& path, core::Timestamp stamp_ns) {
  // Decoded unchanged so that a 16-bit or grey file is refused rather than silently scaled or
  // expanded; OpenCV gives the channels as B, G, R (, A).
  const cv::Mat mat = Decode(path, cv::IMREAD_UNCHANGED);
  if (mat.depth() != CV_8U || (mat.channels() != 3 && mat.channels() != 4)) {
    core::ThrowInput(path, std::nullopt,
                     "colour image is " + Describe(mat) +
                         "; expected 8-bit with 3 channels (an alpha channel is dropped)");
  }
  const int channels = mat.channels();
  core::ColorImage image;
  image.stamp_ns = stamp_ns;
  image.path = path;
  image.width = mat.cols;
  image.height = mat.rows;
  image.rgb.resize(static_cast<std::size_t>(mat.cols) * static_cast<std::size_t>(mat.rows) * 3);
  std::uint8_t* out = image.rgb.data();
  for (int r = 0; r < mat.rows; ++r) {
    const std::uint8_t* in = mat.ptr<std::uint8_t>(r);
    for (int c = 0; c < mat.cols; ++c, in += channels) {
      *out++ = in[2];
      *out++ = in[1];
      *out++ = in[0];
    }
  }
  return image;
}

}  // namespace fieldslam::io
