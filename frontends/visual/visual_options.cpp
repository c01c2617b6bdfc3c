#include "frontends/visual/visual_options.hpp"

#include <opencv2/core/utility.hpp>

namespace fieldslam::frontends::visual {

void ApplyOpenCvThreads(const VisualOdometryOptions& options) {
  if (options.opencv_threads > 0) cv::setNumThreads(options.opencv_threads);
}

}  // namespace fieldslam::frontends::visual
