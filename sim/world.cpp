#include "sim/world.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/error.hpp"

namespace fieldslam::sim {

const char* ClassName(int id) {
  static constexpr const char* kNames[kNumClasses] = {"none", "ground",   "water", "bank",
                                                      "bush", "floating", "trunk", "crown",
                                                      "fuel", "crop",     "weed",  "canal_bed"};
  return id >= 0 && id < kNumClasses ? kNames[id] : "unknown";
}

World::World(double x0, double y0, double resolution_m, int nx, int ny)
    : x0_(x0), y0_(y0), res_(resolution_m), nx_(nx), ny_(ny) {
  if (nx < 2 || ny < 2 || !(resolution_m > 0.0)) {
    core::ThrowInvalidArgument("World needs at least 2 x 2 nodes and a positive resolution");
  }
  height_.assign(static_cast<std::size_t>(nx) * static_cast<std::size_t>(ny), 0.0f);
  class_.assign(height_.size(), kClassGround);
}

namespace {
/// Axis-aligned footprint of a primitive, m.
void Footprint(const Primitive& p, double* x_lo, double* x_hi, double* y_lo, double* y_hi,
               double* z_top) {
  *x_lo = p.center.x() - p.radii.x();
  *x_hi = p.center.x() + p.radii.x();
  *y_lo = p.center.y() - p.radii.y();
  *y_hi = p.center.y() + p.radii.y();
  *z_top = p.center.z() + p.radii.z();
}
}  // namespace

void World::Finalize() {
  const int cells_x = nx_ - 1, cells_y = ny_ - 1;
  bnx_ = (cells_x + kBlock - 1) / kBlock;
  bny_ = (cells_y + kBlock - 1) / kBlock;
  block_max_.assign(static_cast<std::size_t>(bnx_) * static_cast<std::size_t>(bny_),
                    -std::numeric_limits<float>::infinity());
  for (int by = 0; by < bny_; ++by) {
    for (int bx = 0; bx < bnx_; ++bx) {
      float m = -std::numeric_limits<float>::infinity();
      const int ix1 = std::min(nx_ - 1, (bx + 1) * kBlock),
                iy1 = std::min(ny_ - 1, (by + 1) * kBlock);
      for (int iy = by * kBlock; iy <= iy1; ++iy) {
        for (int ix = bx * kBlock; ix <= ix1; ++ix) m = std::max(m, height_[Index(ix, iy)]);
      }
      block_max_[static_cast<std::size_t>(by * bnx_ + bx)] = m;
    }
  }
  block_terrain_max_ = block_max_;
  // Primitives into blocks (CSR: count, prefix sum, fill).
  const double bsize = kBlock * res_;
  auto block_range = [&](const Primitive& p, int* bx0, int* bx1, int* by0, int* by1, double* top) {
    double xl, xh, yl, yh;
    Footprint(p, &xl, &xh, &yl, &yh, top);
    *bx0 = std::clamp(static_cast<int>(std::floor((xl - x0_) / bsize)), 0, bnx_ - 1);
    *bx1 = std::clamp(static_cast<int>(std::floor((xh - x0_) / bsize)), 0, bnx_ - 1);
    *by0 = std::clamp(static_cast<int>(std::floor((yl - y0_) / bsize)), 0, bny_ - 1);
    *by1 = std::clamp(static_cast<int>(std::floor((yh - y0_) / bsize)), 0, bny_ - 1);
  };
  std::vector<std::uint32_t> counts(block_max_.size() + 1, 0);
  for (const auto& p : primitives_) {
    int bx0, bx1, by0, by1;
    double top;
    block_range(p, &bx0, &bx1, &by0, &by1, &top);
    for (int by = by0; by <= by1; ++by) {
      for (int bx = bx0; bx <= bx1; ++bx) {
        const auto b = static_cast<std::size_t>(by * bnx_ + bx);
        ++counts[b + 1];
        block_max_[b] = std::max(block_max_[b], static_cast<float>(top));
      }
    }
  }
  for (std::size_t i = 1; i < counts.size(); ++i) counts[i] += counts[i - 1];
  block_offsets_ = counts;
  block_prims_.assign(counts.back(), 0);
  std::vector<std::uint32_t> fill(counts.begin(), counts.end() - 1);
  for (std::size_t k = 0; k < primitives_.size(); ++k) {
    int bx0, bx1, by0, by1;
    double top;
    block_range(primitives_[k], &bx0, &bx1, &by0, &by1, &top);
    for (int by = by0; by <= by1; ++by) {
      for (int bx = bx0; bx <= bx1; ++bx) {
        block_prims_[fill[static_cast<std::size_t>(by * bnx_ + bx)]++] =
            static_cast<std::uint32_t>(k);
      }
    }
  }
  global_max_ = *std::max_element(block_max_.begin(), block_max_.end());
  snx_ = (bnx_ + 7) / 8;
  sny_ = (bny_ + 7) / 8;
  super_max_.assign(static_cast<std::size_t>(snx_) * static_cast<std::size_t>(sny_),
                    -std::numeric_limits<float>::infinity());
  for (int by = 0; by < bny_; ++by) {
    for (int bx = 0; bx < bnx_; ++bx) {
      float& m = super_max_[static_cast<std::size_t>((by / 8) * snx_ + bx / 8)];
      m = std::max(m, block_max_[static_cast<std::size_t>(by * bnx_ + bx)]);
    }
  }
}

double World::HeightAt(double x, double y) const {
  double gx = std::clamp((x - x0_) / res_, 0.0, static_cast<double>(nx_ - 1));
  double gy = std::clamp((y - y0_) / res_, 0.0, static_cast<double>(ny_ - 1));
  int ix = std::min(static_cast<int>(gx), nx_ - 2), iy = std::min(static_cast<int>(gy), ny_ - 2);
  const double fx = gx - ix, fy = gy - iy;
  const float* row0 = &height_[Index(ix, iy)];
  const float* row1 = row0 + nx_;
  const double a = row0[0] + (row0[1] - row0[0]) * fx;
  const double b = row1[0] + (row1[1] - row1[0]) * fx;
  return a + (b - a) * fy;
}

std::uint8_t World::ClassAt(double x, double y) const {
  const int ix = std::clamp(static_cast<int>(std::lround((x - x0_) / res_)), 0, nx_ - 1);
  const int iy = std::clamp(static_cast<int>(std::lround((y - y0_) / res_)), 0, ny_ - 1);
  return class_[Index(ix, iy)];
}

bool IntersectPrimitive(const Primitive& p, const Eigen::Vector3d& o, const Eigen::Vector3d& d,
                        double t_min, double t_max, double* t, Eigen::Vector3d* normal) {
  const Eigen::Vector3d oc = o - p.center;
  if (p.shape == Primitive::Shape::kEllipsoid) {
    const Eigen::Vector3d inv = p.radii.cwiseInverse();
    const Eigen::Vector3d os = oc.cwiseProduct(inv), ds = d.cwiseProduct(inv);
    const double a = ds.squaredNorm(), b = os.dot(ds), c = os.squaredNorm() - 1.0;
    const double disc = b * b - a * c;
    if (disc < 0.0) return false;
    const double t0 = (-b - std::sqrt(disc)) / a;
    if (t0 < t_min || t0 > t_max) return false;
    *t = t0;
    *normal = (oc + t0 * d).cwiseProduct(inv).cwiseProduct(inv).normalized();
    return true;
  }
  const double r = p.radii.x(), hh = p.radii.z();
  double best = std::numeric_limits<double>::infinity();
  Eigen::Vector3d best_n = Eigen::Vector3d::UnitZ();
  const double a = d.x() * d.x() + d.y() * d.y();
  if (a > 1e-12) {
    const double b = oc.x() * d.x() + oc.y() * d.y();
    const double c = oc.x() * oc.x() + oc.y() * oc.y() - r * r;
    const double disc = b * b - a * c;
    if (disc >= 0.0) {
      const double t0 = (-b - std::sqrt(disc)) / a;
      const double z = oc.z() + t0 * d.z();
      if (t0 >= t_min && t0 <= t_max && std::abs(z) <= hh) {
        best = t0;
        best_n = Eigen::Vector3d(oc.x() + t0 * d.x(), oc.y() + t0 * d.y(), 0.0) / r;
      }
    }
  }
  if (d.z() < -1e-12) {  // top cap, seen from above
    const double tc = (hh - oc.z()) / d.z();
    const double x = oc.x() + tc * d.x(), y = oc.y() + tc * d.y();
    if (tc >= t_min && tc <= t_max && tc < best && x * x + y * y <= r * r) {
      best = tc;
      best_n = Eigen::Vector3d::UnitZ();
    }
  }
  if (!std::isfinite(best)) return false;
  *t = best;
  *normal = best_n;
  return true;
}

bool World::MarchBlock(const Eigen::Vector3d& o, const Eigen::Vector3d& d, int bx, int by,
                       double ta, double tb, double z_low, Hit* hit) const {
  const auto b = static_cast<std::size_t>(by * bnx_ + bx);
  double best_t = std::numeric_limits<double>::infinity();
  Eigen::Vector3d best_n = Eigen::Vector3d::UnitZ();
  std::uint8_t best_cls = kClassNone;
  for (std::uint32_t k = block_offsets_[b]; k < block_offsets_[b + 1]; ++k) {
    const Primitive& p = primitives_[block_prims_[k]];
    double t;
    Eigen::Vector3d n;
    if (IntersectPrimitive(p, o, d, ta - 1e-9, std::min(tb, best_t), &t, &n)) {
      best_t = t;
      best_n = n;
      best_cls = p.cls;
    }
  }
  bool tc_skip = false;
  // Terrain: march the cells of the block between ta and tb. A cell is skipped when the ray
  // passes above its four nodes; otherwise f(t) = z_ray - bilinear height of the cell is
  // checked at the cell's exit and a sign change is refined by regula falsi.
  const double t_end = std::min(tb, best_t);
  if (z_low > block_terrain_max_[b]) tc_skip = true;
  const double inv_res = 1.0 / res_;
  int ix = std::clamp(static_cast<int>(std::floor((o.x() + ta * d.x() - x0_) * inv_res)),
                      bx * kBlock, std::min(bx * kBlock + kBlock - 1, nx_ - 2));
  int iy = std::clamp(static_cast<int>(std::floor((o.y() + ta * d.y() - y0_) * inv_res)),
                      by * kBlock, std::min(by * kBlock + kBlock - 1, ny_ - 2));
  const int sx = d.x() > 0 ? 1 : -1, sy = d.y() > 0 ? 1 : -1;
  const double inv_dx = std::abs(d.x()) > 1e-12 ? 1.0 / d.x() : 0.0;
  const double inv_dy = std::abs(d.y()) > 1e-12 ? 1.0 / d.y() : 0.0;
  constexpr double kInf = std::numeric_limits<double>::infinity();
  double tc = tc_skip ? t_end : ta;
  while (tc < t_end) {
    const double cx0 = X(ix), cy0 = Y(iy);
    const double tx = inv_dx != 0.0 ? (cx0 + (sx > 0 ? res_ : 0.0) - o.x()) * inv_dx : kInf;
    const double ty = inv_dy != 0.0 ? (cy0 + (sy > 0 ? res_ : 0.0) - o.y()) * inv_dy : kInf;
    const double tn = std::min({tx, ty, t_end});
    const float* r0 = &height_[Index(ix, iy)];
    const float* r1 = r0 + nx_;
    const double h00 = r0[0], h10 = r0[1], h01 = r1[0], h11 = r1[1];
    const double cell_max = std::max(std::max(h00, h10), std::max(h01, h11));
    if (o.z() + std::min(tc * d.z(), tn * d.z()) <= cell_max) {
      auto f = [&](double t) {
        const double fx = std::clamp((o.x() + t * d.x() - cx0) * inv_res, 0.0, 1.0);
        const double fy = std::clamp((o.y() + t * d.y() - cy0) * inv_res, 0.0, 1.0);
        const double a = h00 + (h10 - h00) * fx, b = h01 + (h11 - h01) * fx;
        return o.z() + t * d.z() - (a + (b - a) * fy);
      };
      const double fc = f(tc);
      if (fc <= 0.0) {  // starts below the surface (origin under ground)
        best_t = tc;
        best_cls = 0xFF;
        break;
      }
      const double fn = f(tn);
      if (fn <= 0.0) {  // crossing in [tc, tn]
        // Illinois regula falsi: plain regula falsi keeps one end fixed on a convex f (the
        // bilinear height along a ray is quadratic), and returning that end placed hits at
        // the cell's exit, up to a cell behind the surface (3.2 cm RMS vertically on the canal
        // banks, view-dependent). Halving the fixed end's value converges both ends. A ray
        // dipping below and back above within one cell is still missed (both ends above).
        double lo = tc, hi = tn, flo = fc, fhi = fn;
        int side = 0;
        for (int it = 0; it < 40 && hi - lo > 1e-6; ++it) {
          const double tm = lo + (hi - lo) * flo / (flo - fhi);
          const double fm = f(tm);
          if (std::abs(fm) < 1e-6) {  // within 1 um of the surface vertically, either side
            lo = hi = tm;
            break;
          }
          if (fm > 0.0) {
            lo = tm;
            flo = fm;
            if (side == 1) fhi *= 0.5;
            side = 1;
          } else {
            hi = tm;
            fhi = fm;
            if (side == -1) flo *= 0.5;
            side = -1;
          }
        }
        best_t = hi;
        best_cls = 0xFF;
        break;
      }
    }
    tc = tn;
    if (tn >= t_end) break;
    if (tx <= ty) {
      ix += sx;
    } else {
      iy += sy;
    }
    if (ix < 0 || iy < 0 || ix > nx_ - 2 || iy > ny_ - 2) break;
  }
  if (!std::isfinite(best_t)) return false;
  hit->t = best_t;
  hit->point = o + best_t * d;
  if (best_cls == 0xFF) {  // terrain
    const double e = 0.5 * res_;
    const double dzdx = (HeightAt(hit->point.x() + e, hit->point.y()) -
                         HeightAt(hit->point.x() - e, hit->point.y())) /
                        (2 * e);
    const double dzdy = (HeightAt(hit->point.x(), hit->point.y() + e) -
                         HeightAt(hit->point.x(), hit->point.y() - e)) /
                        (2 * e);
    hit->normal = Eigen::Vector3d(-dzdx, -dzdy, 1.0).normalized();
    hit->cls = ClassAt(hit->point.x(), hit->point.y());
  } else {
    hit->normal = best_n;
    hit->cls = best_cls;
  }
  return true;
}

bool World::Raycast(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double max_t,
                    Hit* hit) const {
  double t0 = 0.0, t1 = max_t;
  // Clip to the grid's footprint.
  const double lo[2] = {x0_, y0_};
  const double hi[2] = {X(nx_ - 1), Y(ny_ - 1)};
  for (int a = 0; a < 2; ++a) {
    if (std::abs(d[a]) < 1e-12) {
      if (o[a] < lo[a] || o[a] > hi[a]) return false;
      continue;
    }
    double ta = (lo[a] - o[a]) / d[a], tb = (hi[a] - o[a]) / d[a];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
  }
  // Clip to below the highest surface.
  if (d.z() > 0.0) {
    t1 = std::min(t1, (global_max_ - o.z()) / d.z());
  } else if (d.z() < 0.0) {
    t0 = std::max(t0, (o.z() - global_max_) / -d.z());
  } else if (o.z() > global_max_) {
    return false;
  }
  if (t0 >= t1) return false;
  t0 += 1e-9;
  const double bsize = kBlock * res_;
  const int sx = d.x() > 0 ? 1 : -1, sy = d.y() > 0 ? 1 : -1;
  const double inf = std::numeric_limits<double>::infinity();
  const bool has_x = std::abs(d.x()) > 1e-12, has_y = std::abs(d.y()) > 1e-12;
  const double dtx = has_x ? bsize / std::abs(d.x()) : inf;
  const double dty = has_y ? bsize / std::abs(d.y()) : inf;
  int bx = 0, by = 0;
  double tx = inf, ty = inf;
  auto enter = [&](double t) {  // block DDA state at ray parameter t
    const Eigen::Vector3d p = o + t * d;
    bx = std::clamp(static_cast<int>(std::floor((p.x() - x0_) / bsize)), 0, bnx_ - 1);
    by = std::clamp(static_cast<int>(std::floor((p.y() - y0_) / bsize)), 0, bny_ - 1);
    tx = has_x ? (x0_ + (bx + (sx > 0 ? 1 : 0)) * bsize - o.x()) / d.x() : inf;
    ty = has_y ? (y0_ + (by + (sy > 0 ? 1 : 0)) * bsize - o.y()) / d.y() : inf;
  };
  enter(t0);
  double ta = t0;
  int cur_sbx = -1, cur_sby = -1;
  const double ssize = 8 * bsize;
  while (ta < t1 && bx >= 0 && by >= 0 && bx < bnx_ && by < bny_) {
    const int sbx = bx / 8, sby = by / 8;
    if (sbx != cur_sbx || sby != cur_sby) {  // entering a super-block: skip it whole if above
      cur_sbx = sbx;
      cur_sby = sby;
      const double tsx = has_x ? (x0_ + (sbx + (sx > 0 ? 1 : 0)) * ssize - o.x()) / d.x() : inf;
      const double tsy = has_y ? (y0_ + (sby + (sy > 0 ? 1 : 0)) * ssize - o.y()) / d.y() : inf;
      const double ts = std::min({tsx, tsy, t1});
      const double zl = o.z() + std::min(ta * d.z(), ts * d.z());
      if (zl > super_max_[static_cast<std::size_t>(sby * snx_ + sbx)]) {
        if (ts >= t1) return false;
        ta = ts;
        enter(ts + 1e-9);
        continue;
      }
    }
    const double tb = std::min({tx, ty, t1});
    const double z_low = o.z() + std::min(ta * d.z(), tb * d.z());
    if (z_low <= block_max_[static_cast<std::size_t>(by * bnx_ + bx)]) {
      if (MarchBlock(o, d, bx, by, ta, tb, z_low, hit)) return true;
    }
    ta = tb;
    if (tx <= ty) {
      bx += sx;
      tx += dtx;
    } else {
      by += sy;
      ty += dty;
    }
  }
  return false;
}

double World::CanopyCover(double x, double y) const {
  if (cover_.empty()) return 0.0;
  const int ix = static_cast<int>(std::floor((x - x0_) / cover_cell_));
  const int iy = static_cast<int>(std::floor((y - y0_) / cover_cell_));
  if (ix < 0 || iy < 0 || ix >= cover_nx_ || iy >= cover_ny_) return 0.0;
  return cover_[static_cast<std::size_t>(iy) * static_cast<std::size_t>(cover_nx_) +
                static_cast<std::size_t>(ix)];
}

void World::SetCanopyCover(std::vector<float> cover, int nx, int ny, double cell_m) {
  cover_ = std::move(cover);
  cover_nx_ = nx;
  cover_ny_ = ny;
  cover_cell_ = cell_m;
}

}  // namespace fieldslam::sim
