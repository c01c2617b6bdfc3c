#pragma once
/// Calibration value types: camera intrinsics, stereo rigs, sensor extrinsics, IMU noise.
///
/// Readers in io/ fill these from dataset files (KITTI calib.txt, EuRoC sensor.yaml);
/// frontends consume them without depending on io/. Frames follow the naming rule of
/// core/se3.hpp: `T_body_sensor` maps points from the sensor frame into the body frame.

#include <Eigen/Core>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "core/se3.hpp"

namespace fieldslam::core {

/// Lens distortion model of a camera.
enum class DistortionModel {
  kNone,              ///< No distortion (rectified images).
  kRadialTangential,  ///< Brown-Conrady k1 k2 p1 p2 [k3] (EuRoC "radial-tangential").
  kEquidistant,       ///< Kannala-Brandt fisheye k1 k2 k3 k4 (EuRoC "equidistant").
};

/// Lower-case name of a distortion model ("none", "radial-tangential", "equidistant").
inline const char* ToString(DistortionModel model) {
  switch (model) {
    case DistortionModel::kNone:
      return "none";
    case DistortionModel::kRadialTangential:
      return "radial-tangential";
    case DistortionModel::kEquidistant:
      return "equidistant";
  }
  return "none";
}

/// Pinhole intrinsics of one camera plus its distortion.
struct CameraIntrinsics {
  double fx = 0.0;  ///< Focal length along x, pixels.
  double fy = 0.0;  ///< Focal length along y, pixels.
  double cx = 0.0;  ///< Principal point x, pixels.
  double cy = 0.0;  ///< Principal point y, pixels.
  int width = 0;    ///< Image width, pixels (0 when unknown).
  int height = 0;   ///< Image height, pixels (0 when unknown).
  DistortionModel distortion_model = DistortionModel::kNone;  ///< Lens model.
  std::vector<double> distortion_coefficients;  ///< Coefficients in the model's order.

  /// The 3x3 camera matrix K, pixels.
  Eigen::Matrix3d K() const {
    Eigen::Matrix3d k = Eigen::Matrix3d::Identity();
    k(0, 0) = fx;
    k(1, 1) = fy;
    k(0, 2) = cx;
    k(1, 2) = cy;
    return k;
  }
  /// True when the focal lengths are positive.
  bool valid() const { return fx > 0.0 && fy > 0.0; }
};

/// A stereo rig: two cameras and the pose of the right camera in the left camera's frame.
struct StereoCalibration {
  CameraIntrinsics left;   ///< Left camera (cam0).
  CameraIntrinsics right;  ///< Right camera (cam1).
  SE3 T_left_right;        ///< Maps right-camera points into the left camera frame.
  bool rectified = false;  ///< True when the images are already rectified (KITTI).

  /// Distance between the two optical centres, m.
  double Baseline() const { return T_left_right.translation.norm(); }
};

/// Continuous-time noise model of an IMU (Kalibr / EuRoC convention).
struct ImuNoise {
  double gyroscope_noise_density = 0.0;      ///< Gyro white noise, rad/s/sqrt(Hz).
  double gyroscope_random_walk = 0.0;        ///< Gyro bias diffusion, rad/s^2/sqrt(Hz).
  double accelerometer_noise_density = 0.0;  ///< Accel white noise, m/s^2/sqrt(Hz).
  double accelerometer_random_walk = 0.0;    ///< Accel bias diffusion, m/s^3/sqrt(Hz).
  double rate_hz = 0.0;                      ///< Nominal sample rate, Hz (0 when unknown).
};

/// Everything a dataset says about its sensors.
struct SensorRigCalibration {
  std::optional<StereoCalibration> stereo;  ///< The stereo rig, when the dataset has one.
  std::optional<ImuNoise> imu;              ///< IMU noise parameters, when known.
  double camera_rate_hz = 0.0;              ///< Nominal camera frame rate, Hz (0 unknown).
  /// Extrinsics by sensor name ("cam0", "cam1", "imu0", "velodyne"): T_body_sensor.
  std::map<std::string, SE3> T_body_sensor;
  /// Intrinsics by camera name ("cam0", "label0", "color0"), when the dataset gives them.
  std::map<std::string, CameraIntrinsics> cameras;
  std::string body_frame;  ///< What the body frame is ("cam0" for KITTI, "imu0" for EuRoC).

  /// T_body_sensor of a named sensor, or nullopt when it is not calibrated.
  std::optional<SE3> BodySensor(const std::string& sensor) const {
    const auto it = T_body_sensor.find(sensor);
    if (it == T_body_sensor.end()) return std::nullopt;
    return it->second;
  }
};

}  // namespace fieldslam::core
