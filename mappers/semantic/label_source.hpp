#pragma once
/// Where a keyframe's point labels come from, behind one interface: (a) label images, one
/// class-id image per camera frame as a segmentation network writes them; (b) the classical
/// labeler, needing no trained model: excess green on colour images for vegetation, the
/// point's height above a local ground estimate to split fuel (low vegetation) from canopy
/// and ground from stems, and vertical columns of points for trunks.

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "core/measurements.hpp"
#include "mappers/semantic/class_table.hpp"
#include "mappers/semantic/point_projector.hpp"
#include "mappers/semantic/semantic_options.hpp"

namespace fieldslam::mappers::semantic {

/// One keyframe meeting its image.
struct LabelFrame {
  const core::Measurement* image = nullptr;                 ///< LabelImage or ColorImage.
  const std::vector<Eigen::Vector3f>* points = nullptr;     ///< Body frame at the image time.
  const std::vector<ProjectedPoint>* visible = nullptr;     ///< The visible ones, with pixels.
  Eigen::Matrix3f R_up_body = Eigen::Matrix3f::Identity();  ///< Body into a z-up frame.
};

/// A label for a visible point (same order as LabelFrame::visible); label < 0: none.
struct PointLabel {
  int label = -1;
  float confidence = 0.0f;
};

/// What went wrong with one frame (the mapper warns, naming the frame).
struct LabelProblems {
  std::size_t ids_outside_table = 0;  ///< Pixels with ids the class table lacks.
};

/// A label source.
class LabelSource {
 public:
  virtual ~LabelSource() = default;
  /// The measurement kind it takes: "label" or "color".
  virtual const char* image_kind() const = 0;
  /// Labels `frame`'s visible points into `out` (resized to match).
  virtual void Label(const LabelFrame& frame, std::vector<PointLabel>* out,
                     LabelProblems* problems) = 0;
};

/// Label images: the class id of the point's pixel, with confidence `label_accuracy`;
/// pixels of class "none" label nothing.
std::unique_ptr<LabelSource> MakeImageLabelSource(const ClassTable& table, double confidence);

/// The classical labeler on colour images (ClassicalOptions); needs "ground", "fuel",
/// "crown" and "trunk" in the class table (throws kConfig naming the missing one).
std::unique_ptr<LabelSource> MakeClassicalLabeler(const ClassTable& table,
                                                  const ClassicalOptions& options);

}  // namespace fieldslam::mappers::semantic
