#include "mappers/semantic/point_projector.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace fieldslam::mappers::semantic {

PointProjector::PointProjector(const core::CameraIntrinsics& intrinsics,
                               const ProjectionLimits& limits)
    : intrinsics_(intrinsics), limits_(limits) {
  for (std::size_t k = 0; k < intrinsics.distortion_coefficients.size() && k < 5; ++k)
    k_[k] = static_cast<float>(intrinsics.distortion_coefficients[k]);
  // The largest normalized radius where the lens model still maps farther rays farther out:
  // beyond it the polynomial folds back and a ray far off-axis would land inside the image.
  float previous = 0.0f;
  for (int k = 1; k <= 3000; ++k) {
    const float r = 0.001f * static_cast<float>(k);
    float xd = 0.0f, yd = 0.0f;
    Distort(r, 0.0f, &xd, &yd);
    if (!(xd > previous)) break;
    previous = xd;
    max_radius2_ = r * r;
  }
  const int cell = std::max(1, limits.cell_px);
  cells_x_ = (intrinsics.width + cell - 1) / cell;
  cells_y_ = (intrinsics.height + cell - 1) / cell;
  nearest_.assign(static_cast<std::size_t>(cells_x_) * cells_y_,
                  std::numeric_limits<float>::infinity());
}

void PointProjector::Distort(float x, float y, float* xd, float* yd) const {
  switch (intrinsics_.distortion_model) {
    case core::DistortionModel::kNone:
      *xd = x;
      *yd = y;
      return;
    case core::DistortionModel::kRadialTangential: {
      const float r2 = x * x + y * y;
      const float radial = 1.0f + r2 * (k_[0] + r2 * (k_[1] + r2 * k_[4]));
      *xd = x * radial + 2.0f * k_[2] * x * y + k_[3] * (r2 + 2.0f * x * x);
      *yd = y * radial + k_[2] * (r2 + 2.0f * y * y) + 2.0f * k_[3] * x * y;
      return;
    }
    case core::DistortionModel::kEquidistant: {
      const float r = std::sqrt(x * x + y * y);
      if (r < 1e-8f) {
        *xd = x;
        *yd = y;
        return;
      }
      const float th = std::atan(r), th2 = th * th;
      const float thd = th * (1.0f + th2 * (k_[0] + th2 * (k_[1] + th2 * (k_[2] + th2 * k_[3]))));
      *xd = x * thd / r;
      *yd = y * thd / r;
      return;
    }
  }
}

bool PointProjector::Project(const Eigen::Vector3f& p, float* u, float* v) const {
  if (!(p.z() > 1e-3f)) return false;
  const float x = p.x() / p.z(), y = p.y() / p.z();
  if (x * x + y * y > max_radius2_) return false;  // where the lens model folds back
  float xd = 0, yd = 0;
  Distort(x, y, &xd, &yd);
  *u = static_cast<float>(intrinsics_.fx) * xd + static_cast<float>(intrinsics_.cx);
  *v = static_cast<float>(intrinsics_.fy) * yd + static_cast<float>(intrinsics_.cy);
  return *u > -0.5f && *v > -0.5f && *u < static_cast<float>(intrinsics_.width) - 0.5f &&
         *v < static_cast<float>(intrinsics_.height) - 0.5f;
}

const std::vector<ProjectedPoint>& PointProjector::Visible(
    const std::vector<Eigen::Vector3f>& points, const Eigen::Matrix3f& R_camera_body,
    const Eigen::Vector3f& t_camera_body) {
  candidates_.clear();
  visible_.clear();
  std::fill(nearest_.begin(), nearest_.end(), std::numeric_limits<float>::infinity());
  const float min2 = static_cast<float>(limits_.min_range_m * limits_.min_range_m);
  const float max2 = static_cast<float>(limits_.max_range_m * limits_.max_range_m);
  const float cell = static_cast<float>(std::max(1, limits_.cell_px));
  const auto cell_of = [&](float u, float v) {
    const int cx = std::clamp(static_cast<int>((u + 0.5f) / cell), 0, cells_x_ - 1);
    const int cy = std::clamp(static_cast<int>((v + 0.5f) / cell), 0, cells_y_ - 1);
    return std::pair<int, int>(cx, cy);
  };
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector3f p = R_camera_body * points[i] + t_camera_body;
    const float r2 = p.squaredNorm();
    if (r2 < min2 || r2 > max2) continue;
    ProjectedPoint q;
    if (!Project(p, &q.u, &q.v)) continue;
    q.index = static_cast<std::uint32_t>(i);
    q.depth = p.z();
    const auto [cx, cy] = cell_of(q.u, q.v);
    float& nearest = nearest_[static_cast<std::size_t>(cy) * cells_x_ + cx];
    nearest = std::min(nearest, q.depth);
    candidates_.push_back(q);
  }
  const float margin = static_cast<float>(limits_.margin_m);
  const float rel = static_cast<float>(limits_.margin_rel);
  for (const ProjectedPoint& q : candidates_) {
    const auto [cx, cy] = cell_of(q.u, q.v);
    float nearest = std::numeric_limits<float>::infinity();
    for (int y = std::max(0, cy - 1); y <= std::min(cells_y_ - 1, cy + 1); ++y)
      for (int x = std::max(0, cx - 1); x <= std::min(cells_x_ - 1, cx + 1); ++x)
        nearest = std::min(nearest, nearest_[static_cast<std::size_t>(y) * cells_x_ + x]);
    if (q.depth <= nearest + margin + rel * q.depth) visible_.push_back(q);
  }
  return visible_;
}

}  // namespace fieldslam::mappers::semantic
