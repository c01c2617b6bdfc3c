#include "frontends/visual/visual_options.hpp"

#include <opencv2/core/utility.hpp>

#include "frontends/visual/visual_types.hpp"

namespace fieldslam::frontends::visual {

void ApplyOpenCvThreads(const VisualOdometryOptions& options) {
  if (options.opencv_threads > 0) cv::setNumThreads(options.opencv_threads);
}

const char* ToString(TrackingStatus status) {
  switch (status) {
    case TrackingStatus::kInitialized:
      return "initialized";
    case TrackingStatus::kOk:
      return "ok";
    case TrackingStatus::kLost:
      return "lost";
    case TrackingStatus::kReinitialized:
      return "reinitialized";
    case TrackingStatus::kSkipped:
      return "skipped";
  }
  return "skipped";
}

}  // namespace fieldslam::frontends::visual
