#pragma once
/// Pinhole camera rendered by ray casting the textured world, with a class-label image.
///
/// Camera frame: z forward, x right, y down; pixel (u, v) = (fx X/Z + cx, fy Y/Z + cy) with
/// (u, v) = (0, 0) the centre of the top-left pixel. No distortion. Surfaces carry procedural
/// value-noise textures (three octaves, 2.5 to 25 cycles per metre) chosen by class and by the
/// dominant axis of the normal, so ORB finds corners everywhere except on water and sky.
/// Shading: Lambert with a fixed sun plus ambient, distance haze, per-pixel noise.
/// With CameraOptions::supersampling n > 1 each pixel averages n x n rays spread over its area
/// (a box filter: edges and far textures land between pixels as a sensor sees them).
/// Colour (optional, same ray cast): a per-class RGB albedo (ColorAlbedo) times the same texture
/// modulation and shading, hazed towards SkyRgb, plus per-channel noise from its own seed.

#include <Eigen/Core>
#include <cstdint>
#include <optional>

#include "core/measurements.hpp"
#include "core/se3.hpp"
#include "sim/sim_options.hpp"
#include "sim/world.hpp"

namespace fieldslam::sim {

/// The camera's geometry and renderer.
class CameraModel {
 public:
  /// Validates the options (throws kConfig).
  explicit CameraModel(const CameraOptions& options);
  /// Pixel of a point in the camera frame (m); nullopt behind the camera or outside the image.
  std::optional<Eigen::Vector2d> Project(const Eigen::Vector3d& p_cam) const;
  /// Unit ray in the camera frame through pixel (u, v).
  Eigen::Vector3d Ray(double u, double v) const;
  /// Renders grey (and optionally label and colour) images from pose T_world_cam; `noise_seed`
  /// seeds the grey pixel noise, `color_noise_seed` the colour's (a hash per pixel, so rows can
  /// render in any order). Grey and labels do not depend on whether colour is rendered.
  void Render(const World& world, const core::SE3& T_world_cam, std::uint64_t noise_seed,
              core::ImageU8* gray, core::ImageU8* labels, core::ColorImage* color = nullptr,
              std::uint64_t color_noise_seed = 0) const;

 private:
  CameraOptions o_;
};

/// Grey value 0..255 of a surface hit seen along `dir` (unit, world), before noise.
double ShadeHit(const Hit& hit, const Eigen::Vector3d& dir);
/// Grey value of the sky along `dir`.
double SkyGrey(const Eigen::Vector3d& dir);
/// RGB colour 0..255 of the sky along `dir` (pale at the horizon, bluer towards the zenith).
Eigen::Vector3d SkyRgb(const Eigen::Vector3d& dir);
/// RGB albedo 0..255 of a class (the colour of a fully lit, untextured surface).
Eigen::Vector3d ColorAlbedo(std::uint8_t cls);

/// Replaces a fraction 0..1 of the labels, chosen per pixel by a hash of `seed`, with a uniformly
/// drawn other class id in 0 .. kNumClasses - 1 (a segmentation network's errors); returns the
/// number of pixels changed.
std::size_t CorruptLabels(double fraction, std::uint64_t seed, core::ImageU8* labels);

}  // namespace fieldslam::sim
