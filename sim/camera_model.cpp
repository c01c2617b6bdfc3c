#include "sim/camera_model.hpp"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

#include "core/error.hpp"
#include "sim/random.hpp"

namespace fieldslam::sim {

namespace {

/// Cheap lattice hash to [0, 1).
inline double Lattice2(std::int64_t x, std::int64_t y, std::uint64_t seed) {
  std::uint64_t h = static_cast<std::uint64_t>(x) * 0x9E3779B185EBCA87ULL ^
                    static_cast<std::uint64_t>(y) * 0xC2B2AE3D27D4EB4FULL ^ seed;
  h ^= h >> 29;
  h *= 0xBF58476D1CE4E5B9ULL;
  h ^= h >> 32;
  return static_cast<double>(h >> 11) * 0x1.0p-53;
}

inline double Noise2(double x, double y, std::uint64_t seed) {
  const double fx = std::floor(x), fy = std::floor(y);
  const auto ix = static_cast<std::int64_t>(fx), iy = static_cast<std::int64_t>(fy);
  double tx = x - fx, ty = y - fy;
  tx = tx * tx * (3.0 - 2.0 * tx);
  ty = ty * ty * (3.0 - 2.0 * ty);
  const double a = Lattice2(ix, iy, seed), b = Lattice2(ix + 1, iy, seed);
  const double c = Lattice2(ix, iy + 1, seed), d = Lattice2(ix + 1, iy + 1, seed);
  const double ab = a + (b - a) * tx;
  return ab + (c + (d - c) * tx - ab) * ty;
}

struct Material {
  double albedo;    // mean grey 0..255
  double contrast;  // texture amplitude 0..1
  double scale;     // base frequency, cycles per metre
};

Material MaterialOf(std::uint8_t cls) {
  switch (cls) {
    case kClassGround:
      return {125, 0.55, 2.5};
    case kClassWater:
      return {55, 0.12, 0.8};
    case kClassBank:
      return {105, 0.6, 3.0};
    case kClassBush:
      return {80, 0.7, 4.0};
    case kClassFloating:
      return {200, 0.35, 5.0};
    case kClassTrunk:
      return {85, 0.6, 6.0};
    case kClassCrown:
      return {70, 0.7, 3.5};
    case kClassFuel:
      return {95, 0.65, 5.0};
    case kClassCrop:
      return {150, 0.5, 20.0};
    case kClassWeed:
      return {170, 0.5, 25.0};
    case kClassCanalBed:
      return {110, 0.5, 3.0};
    default:
      return {128, 0.5, 3.0};
  }
}

/// The factors of a hit's shading: value = haze * albedo * texture * light + (1 - haze) * sky.
struct Shading {
  double texture;  // procedural texture modulation around 1
  double light;    // Lambert + ambient
  double haze;     // distance attenuation 0..1
};

Shading ShadingOf(const Hit& hit, const Material& m) {
  const Eigen::Vector3d& n = hit.normal;
  const Eigen::Vector3d& p = hit.point;
  double a = p.x(), b = p.y();
  const double ax = std::abs(n.x()), ay = std::abs(n.y()), az = std::abs(n.z());
  if (ax >= ay && ax >= az) {
    a = p.y();
    b = p.z();
  } else if (ay >= az) {
    a = p.x();
    b = p.z();
  }
  const std::uint64_t seed = 0x51A7ULL + hit.cls;
  const double f = m.scale;
  const double tex = 0.5 * (2.0 * Noise2(a * f, b * f, seed) - 1.0) +
                     0.3 * (2.0 * Noise2(a * f * 3.1, b * f * 3.1, seed + 1) - 1.0) +
                     0.2 * (2.0 * Noise2(a * f * 9.7, b * f * 9.7, seed + 2) - 1.0);
  static const Eigen::Vector3d kSun = Eigen::Vector3d(0.3, 0.2, 0.9).normalized();
  return {1.0 + m.contrast * 1.6 * tex, 0.45 + 0.75 * std::max(0.0, n.dot(kSun)),
          std::exp(-hit.t / 250.0)};
}

double GreyOf(const Shading& s, const Material& m, const Eigen::Vector3d& dir) {
  double g = m.albedo * s.texture * s.light;
  g = s.haze * g + (1.0 - s.haze) * SkyGrey(dir);
  return std::clamp(g, 0.0, 255.0);
}

/// Triangular noise in (-amp, amp) with std amp / sqrt(6), from two hashes of pixel `pix`.
inline double PixelNoise(std::int64_t pix, std::int64_t stream, std::uint64_t seed, double amp) {
  return amp * (Lattice2(pix, stream, seed) + Lattice2(pix, stream + 1, seed) - 1.0);
}

inline std::uint8_t ToByte(double x) {
  return static_cast<std::uint8_t>(std::clamp(std::lround(x), 0L, 255L));
}

}  // namespace

double SkyGrey(const Eigen::Vector3d& dir) {
  return std::clamp(185.0 + 55.0 * dir.z(), 0.0, 255.0);
}

Eigen::Vector3d SkyRgb(const Eigen::Vector3d& dir) {
  const double z = std::clamp(dir.z(), 0.0, 1.0);  // below the horizon: the horizon's haze
  return Eigen::Vector3d(190.0 - 60.0 * z, 208.0 - 25.0 * z, 232.0 + 10.0 * z)
      .cwiseMax(0.0)
      .cwiseMin(255.0);
}

Eigen::Vector3d ColorAlbedo(std::uint8_t cls) {
  switch (cls) {
    case kClassGround:  // soil and litter, brown-grey
      return {132, 116, 100};
    case kClassWater:  // dark blue-grey
      return {44, 56, 70};
    case kClassBank:  // earth with sparse grass, brown-green
      return {112, 106, 82};
    case kClassBush:  // green
      return {62, 98, 48};
    case kClassFloating:  // pale plastic and foam
      return {205, 200, 190};
    case kClassTrunk:  // bark, dark brown-grey
      return {94, 80, 68};
    case kClassCrown:  // dark green needles and leaves
      return {50, 76, 46};
    case kClassFuel:  // low vegetation, lighter yellow-green
      return {118, 130, 60};
    case kClassCrop:  // green
      return {95, 165, 70};
    case kClassWeed:  // lighter, yellower green
      return {130, 185, 75};
    case kClassCanalBed:  // dry silt, light brown
      return {152, 130, 104};
    default:
      return {128, 128, 128};
  }
}

double ShadeHit(const Hit& hit, const Eigen::Vector3d& dir) {
  const Material m = MaterialOf(hit.cls);
  return GreyOf(ShadingOf(hit, m), m, dir);
}

std::size_t CorruptLabels(double fraction, std::uint64_t seed, core::ImageU8* labels) {
  if (!(fraction > 0.0)) return 0;
  std::size_t changed = 0;
  for (std::size_t i = 0; i < labels->pixels.size(); ++i) {
    const auto pix = static_cast<std::int64_t>(i);
    if (Lattice2(pix, 1, seed) >= fraction) continue;
    // One of the kNumClasses - 1 other ids, uniformly.
    auto other = static_cast<int>(Lattice2(pix, 2, seed) * (kNumClasses - 1));
    if (other >= labels->pixels[i]) ++other;
    labels->pixels[i] = static_cast<std::uint8_t>(other);
    ++changed;
  }
  return changed;
}

CameraModel::CameraModel(const CameraOptions& options) : o_(options) {}

std::optional<Eigen::Vector2d> CameraModel::Project(const Eigen::Vector3d& p) const {
  if (p.z() <= 1e-9) return std::nullopt;
  const Eigen::Vector2d uv(o_.fx * p.x() / p.z() + o_.cx, o_.fy * p.y() / p.z() + o_.cy);
  if (uv.x() < -0.5 || uv.y() < -0.5 || uv.x() > o_.width - 0.5 || uv.y() > o_.height - 0.5) {
    return std::nullopt;
  }
  return uv;
}

Eigen::Vector3d CameraModel::Ray(double u, double v) const {
  return Eigen::Vector3d((u - o_.cx) / o_.fx, (v - o_.cy) / o_.fy, 1.0).normalized();
}

void CameraModel::Render(const World& world, const core::SE3& T_world_cam, std::uint64_t noise_seed,
                         core::ImageU8* gray, core::ImageU8* labels, core::ColorImage* color,
                         std::uint64_t color_noise_seed) const {
  const int w = o_.width, h = o_.height;
  const std::size_t num_pixels = static_cast<std::size_t>(w) * static_cast<std::size_t>(h);
  gray->width = w;
  gray->height = h;
  gray->pixels.assign(num_pixels, 0);
  if (labels) {
    labels->width = w;
    labels->height = h;
    labels->pixels.assign(num_pixels, 0);
  }
  if (color) {
    color->width = w;
    color->height = h;
    color->rgb.assign(3 * num_pixels, 0);
  }
  const Eigen::Matrix3d R = T_world_cam.rotation.toRotationMatrix();
  const Eigen::Vector3d o = T_world_cam.translation;
  const double amp = o_.pixel_noise * std::sqrt(6.0);
  // One ray: grey, colour (when asked) and class at image position (u, v).
  const auto shade = [&](double u, double v, double* g, Eigen::Vector3d* rgb, std::uint8_t* cls) {
    const Eigen::Vector3d d = R * Ray(u, v);
    Hit hit;
    *cls = kClassNone;
    if (world.Raycast(o, d, 400.0, &hit)) {
      const Material m = MaterialOf(hit.cls);
      const Shading s = ShadingOf(hit, m);
      *g = GreyOf(s, m, d);
      if (color) {
        *rgb = s.haze * (ColorAlbedo(hit.cls) * (s.texture * s.light)) + (1.0 - s.haze) * SkyRgb(d);
      }
      *cls = hit.cls;
    } else {
      *g = SkyGrey(d);
      if (color) *rgb = SkyRgb(d);
    }
  };
  // Supersampling: n x n rays on a regular grid over the pixel, averaged; the class is the one
  // of the sample nearest the centre.
  const int n = std::max(1, o_.supersampling);
  const int centre = (n - 1) / 2;
  tbb::parallel_for(0, h, [&](int v) {
    for (int u = 0; u < w; ++u) {
      double g = 0.0;
      Eigen::Vector3d rgb = Eigen::Vector3d::Zero();
      std::uint8_t cls = kClassNone;
      if (n == 1) {
        shade(u, v, &g, &rgb, &cls);
      } else {
        for (int sy = 0; sy < n; ++sy) {
          for (int sx = 0; sx < n; ++sx) {
            double gs = 0.0;
            Eigen::Vector3d rgbs = Eigen::Vector3d::Zero();
            std::uint8_t c = kClassNone;
            shade(u + (sx + 0.5) / n - 0.5, v + (sy + 0.5) / n - 0.5, &gs, &rgbs, &c);
            g += gs;
            rgb += rgbs;
            if (sx == centre && sy == centre) cls = c;
          }
        }
        g /= n * n;
        rgb /= n * n;
      }
      const std::int64_t pix = static_cast<std::int64_t>(v) * w + u;
      g += PixelNoise(pix, 1, noise_seed, amp);
      const auto i = static_cast<std::size_t>(pix);
      gray->pixels[i] = ToByte(g);
      if (labels) labels->pixels[i] = cls;
      if (color) {
        for (int c = 0; c < 3; ++c) {
          color->rgb[3 * i + static_cast<std::size_t>(c)] = ToByte(
              std::clamp(rgb[c], 0.0, 255.0) + PixelNoise(pix, 1 + 2 * c, color_noise_seed, amp));
        }
      }
    }
  });
}

}  // namespace fieldslam::sim
