#include "eval/seed_metrics.hpp"

#include <cmath>
#include <limits>

#include "core/error.hpp"
#include "core/strings.hpp"

namespace fieldslam::eval {

AxisRmse ComputeAxisRmse(const std::vector<Eigen::Vector3d>& ref,
                         const std::vector<Eigen::Vector3d>& est) {
  if (ref.size() != est.size() || ref.empty()) {
    core::ThrowInvalidArgument("per-axis RMSE needs equal, non-empty position lists");
  }
  Eigen::Vector3d sq = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < ref.size(); ++i) sq += (est[i] - ref[i]).cwiseAbs2();
  sq /= static_cast<double>(ref.size());
  AxisRmse r;
  r.x = std::sqrt(sq.x());
  r.y = std::sqrt(sq.y());
  r.z = std::sqrt(sq.z());
  r.mean = (r.x + r.y + r.z) / 3.0;
  return r;
}

std::vector<Stratum> StratifyByAccuracy(const std::vector<double>& errors,
                                        const std::vector<double>& accuracy_m,
                                        const std::vector<double>& thresholds_m) {
  if (errors.size() != accuracy_m.size()) {
    core::ThrowInvalidArgument("stratified APE: one accuracy per error value is needed");
  }
  std::vector<Stratum> out;
  auto make = [&](const std::string& label, double thr) {
    Stratum s;
    s.label = label;
    s.threshold_m = thr;
    std::vector<double> sel;
    for (std::size_t i = 0; i < errors.size(); ++i) {
      if (accuracy_m[i] < thr) sel.push_back(errors[i]);
    }
    s.count = sel.size();
    if (!sel.empty()) s.stats = ComputeStatistics(sel);
    out.push_back(s);
  };
  for (double t : thresholds_m) {
    if (!(t > 0.0)) core::ThrowInvalidArgument("stratified APE: thresholds must be > 0");
    make("accuracy < " + core::FormatDouble(t) + " m", t);
  }
  make("all", std::numeric_limits<double>::infinity());
  return out;
}

double SegmentationAccuracyScore(const std::vector<double>& gt, const std::vector<double>& rt) {
  if (gt.size() != rt.size() || gt.empty()) {
    core::ThrowInvalidArgument("segmentation score needs equal, non-empty GT and RT series");
  }
  double sum = 0.0;
  for (std::size_t i = 0; i < gt.size(); ++i) {
    if (!(gt[i] > 0.0) || !std::isfinite(gt[i]) || !std::isfinite(rt[i])) {
      throw core::Error(core::ErrorKind::kInput, {},
                        "segmentation score: ground truth #" + std::to_string(i + 1) +
                            " must be a finite positive value (got " + core::FormatDouble(gt[i]) +
                            ", recovered " + core::FormatDouble(rt[i]) + ")");
    }
    sum += 100.0 - std::abs(gt[i] - rt[i]) / gt[i] * 100.0;
  }
  return sum / static_cast<double>(gt.size());
}

std::optional<double> ElevationRaster::Sample(double x, double y) const {
  if (rows == 0 || cols == 0 || !(cell_m > 0.0)) return std::nullopt;
  const double fc = (x - x0) / cell_m - 0.5;  // continuous column of cell centres
  const double fr = (y0 - y) / cell_m - 0.5;
  if (!(fc >= 0.0) || !(fr >= 0.0)) return std::nullopt;
  const auto c0 = static_cast<std::size_t>(std::floor(fc));
  const auto r0 = static_cast<std::size_t>(std::floor(fr));
  if (c0 >= cols || r0 >= rows) return std::nullopt;
  const std::size_t c1 = std::min(c0 + 1, cols - 1);
  const std::size_t r1 = std::min(r0 + 1, rows - 1);
  const double a = fc - static_cast<double>(c0);
  const double b = fr - static_cast<double>(r0);
  const double v00 = z[r0 * cols + c0], v01 = z[r0 * cols + c1];
  const double v10 = z[r1 * cols + c0], v11 = z[r1 * cols + c1];
  if (!std::isfinite(v00) || !std::isfinite(v01) || !std::isfinite(v10) || !std::isfinite(v11)) {
    return std::nullopt;
  }
  return (1 - b) * ((1 - a) * v00 + a * v01) + b * ((1 - a) * v10 + a * v11);
}

std::vector<ProfileComparison> CompareRastersAlongProfiles(const ElevationRaster& a,
                                                           const ElevationRaster& b,
                                                           const std::vector<Profile>& profiles) {
  for (const ElevationRaster* r : {&a, &b}) {
    if (r->z.size() != r->rows * r->cols || !(r->cell_m > 0.0)) {
      core::ThrowInvalidArgument("raster: size does not match rows x cols, or cell size <= 0");
    }
  }
  std::vector<ProfileComparison> out;
  for (const Profile& p : profiles) {
    if (p.vertices.size() < 2 || !(p.step_m > 0.0)) {
      core::ThrowInvalidArgument("profile '" + p.name + "': needs 2+ vertices and a step > 0");
    }
    std::vector<double> za, zb;
    auto take = [&](const Eigen::Vector2d& q) {
      const auto va = a.Sample(q.x(), q.y());
      const auto vb = b.Sample(q.x(), q.y());
      if (va && vb) {
        za.push_back(*va);
        zb.push_back(*vb);
      }
    };
    for (std::size_t k = 0; k + 1 < p.vertices.size(); ++k) {
      const Eigen::Vector2d d = p.vertices[k + 1] - p.vertices[k];
      const double len = d.norm();
      const auto steps = static_cast<std::size_t>(std::floor(len / p.step_m));
      for (std::size_t s = 0; s < steps; ++s) {
        take(p.vertices[k] + d * (static_cast<double>(s) * p.step_m / len));
      }
    }
    take(p.vertices.back());
    if (za.size() < 2) {
      throw core::Error(core::ErrorKind::kInput, {},
                        "profile '" + p.name +
                            "': fewer than 2 samples where both rasters "
                            "have data");
    }
    ProfileComparison c;
    c.name = p.name;
    c.samples = za.size();
    const double n = static_cast<double>(za.size());
    double ma = 0, mb = 0, sse = 0, bias = 0;
    for (std::size_t i = 0; i < za.size(); ++i) {
      ma += za[i];
      mb += zb[i];
      sse += (zb[i] - za[i]) * (zb[i] - za[i]);
      bias += zb[i] - za[i];
    }
    ma /= n;
    mb /= n;
    c.rmse_m = std::sqrt(sse / n);
    c.bias_m = bias / n;
    double sab = 0, saa = 0, sbb = 0;
    for (std::size_t i = 0; i < za.size(); ++i) {
      sab += (za[i] - ma) * (zb[i] - mb);
      saa += (za[i] - ma) * (za[i] - ma);
      sbb += (zb[i] - mb) * (zb[i] - mb);
    }
    if (saa > 0.0 && sbb > 0.0) c.pearson = sab / std::sqrt(saa * sbb);
    out.push_back(c);
  }
  return out;
}

}  // namespace fieldslam::eval
