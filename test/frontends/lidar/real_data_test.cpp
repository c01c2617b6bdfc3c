// Real data: the small_gicp scan pair, the libpointmatcher car pair, six KITTI 00 scans and
// three moving Ouster OS1-128 frames, all read through io/ (the two scan folders through the
// dataset façade's plain-scan-folder source, stamped at 10 Hz by file order).
#include <gtest/gtest.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <chrono>
#include <nanoflann.hpp>

#include "frontends/lidar/lidar_odometry.hpp"
#include "frontends/lidar/scan_pair_registration.hpp"
#include "frontends/lidar/voxel_downsample.hpp"
#include "io/dataset.hpp"
#include "io/point_cloud_io.hpp"
#include "io/trajectory_io.hpp"
#include "io/xyz_text_io.hpp"
#include "test/frontends/lidar/lidar_test_support.hpp"
#include "test/support/data.hpp"

namespace fieldslam::frontends::lidar {
namespace {

using testing::Positions;
using testing::RotationErrorDeg;
using testing::TranslationError;

// The scans of a shared scan folder, in file order, through io::OpenDataset.
std::vector<core::LidarScan> ReadScanFolder(const std::string& relative) {
  auto source = io::OpenDataset(test::SharedDataPath(relative));
  std::vector<core::LidarScan> scans;
  while (auto m = source->Next()) {
    scans.push_back(*std::get<std::shared_ptr<const core::LidarScan>>(*m));
  }
  return scans;
}

TEST(RealData, ScanPairMatchesTheReferenceTransform) {
  FIELDSLAM_REQUIRE_SHARED_DATA("registration_pairs/scan_pair/source.ply");
  const auto source = Positions(
      io::ReadPointCloud(test::SharedDataPath("registration_pairs/scan_pair/source.ply")).scan);
  const auto target = Positions(
      io::ReadPointCloud(test::SharedDataPath("registration_pairs/scan_pair/target.ply")).scan);
  const core::SE3 reference = core::SE3::FromMatrix(testing::ReadMatrix4(
      test::SharedDataPath("registration_pairs/scan_pair/T_target_source.txt")));
  const RegistrationResult r = RegisterScanPair(source, target, core::SE3(), {});
  const double mm = 1000 * TranslationError(r.T_target_source, reference);
  const double deg = RotationErrorDeg(r.T_target_source, reference);
  std::cout << "scan_pair: " << mm << " mm, " << deg << " deg from the reference; " << r.iterations
            << " iterations, inlier ratio " << r.inlier_ratio << "\n";
  EXPECT_LT(mm, 25.0);
  EXPECT_LT(deg, 0.5);
  EXPECT_TRUE(r.converged);
  // The finest stage's information comes with the result (it was never filled before: the
  // stage loop compared the address of a copy with the last stage's).
  EXPECT_GT(r.hessian.trace(), 0.0);
  EXPECT_GT(r.degeneracy.modes.eigenvalues.maxCoeff(), 0.0);
}

TEST(RealData, CarPairConvergesFromTheIdentity) {
  FIELDSLAM_REQUIRE_SHARED_DATA("registration_pairs/libpointmatcher/carCloudList.csv");
  const std::string dir = test::SharedDataPath("registration_pairs/libpointmatcher/");
  const auto target = Positions(io::ReadXyzText(dir + "car_cloud400.csv").scan);
  const auto source = Positions(io::ReadXyzText(dir + "car_cloud401.csv").scan);
  const auto poses = testing::ReadPoseList(dir + "carCloudList.csv");
  const core::SE3 listed = core::SE3::FromMatrix(poses.at("car_cloud400.csv")).Inverse() *
                           core::SE3::FromMatrix(poses.at("car_cloud401.csv"));
  const RegistrationResult r = RegisterScanPair(source, target, core::SE3(), {});
  const double mm = 1000 * TranslationError(r.T_target_source, listed);
  const double deg = RotationErrorDeg(r.T_target_source, listed);
  std::cout << "car pair: listed motion " << listed.translation.norm() << " m, "
            << core::AngleOf(listed.rotation) * 180 / M_PI << " deg; result differs by " << mm
            << " mm, " << deg << " deg; inlier ratio " << r.inlier_ratio << "\n";
  EXPECT_LT(mm, 50.0);
  EXPECT_LT(deg, 0.5);
}

// --- An independent reference for KITTI: point-to-plane ICP on full-resolution clouds with a
// kd-tree (nanoflann) and PCA normals, scan to scan, many iterations, tight convergence.
struct Cloud {
  std::vector<Eigen::Vector3d> points;
  std::size_t kdtree_get_point_count() const { return points.size(); }
  double kdtree_get_pt(std::size_t i, std::size_t d) const { return points[i][d]; }
  template <class Box>
  bool kdtree_get_bbox(Box&) const {
    return false;
  }
};
using KdTree =
    nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, Cloud>, Cloud, 3>;

core::SE3 ReferencePointToPlane(const std::vector<Eigen::Vector3d>& source,
                                const std::vector<Eigen::Vector3d>& target, core::SE3 T) {
  Cloud cloud{target};
  KdTree tree(3, cloud, nanoflann::KDTreeSingleIndexAdaptorParams(10));
  tree.buildIndex();
  std::vector<Eigen::Vector3d> normals(target.size(), Eigen::Vector3d::Zero());
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, target.size()), [&](const auto& range) {
    std::uint32_t idx[10];
    double d2[10];
    for (std::size_t i = range.begin(); i != range.end(); ++i) {
      const std::size_t n = tree.knnSearch(target[i].data(), 10, idx, d2);
      if (n < 10 || d2[9] > 1.0) continue;
      Eigen::Vector3d mean = Eigen::Vector3d::Zero();
      for (std::size_t k = 0; k < n; ++k) mean += target[idx[k]];
      mean /= static_cast<double>(n);
      Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
      for (std::size_t k = 0; k < n; ++k) {
        cov += (target[idx[k]] - mean) * (target[idx[k]] - mean).transpose();
      }
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
      if (eig.eigenvalues()[0] < 0.05 * eig.eigenvalues()[1])
        normals[i] = eig.eigenvectors().col(0);
    }
  });
  using System = std::pair<core::Matrix6d, core::Vector6d>;
  for (const double max_distance : {1.0, 0.5, 0.2}) {
    for (int iteration = 0; iteration < 60; ++iteration) {
      const Eigen::Matrix3d R = T.rotation.toRotationMatrix();
      const System sys = tbb::parallel_reduce(
          tbb::blocked_range<std::size_t>(0, source.size()),
          System(core::Matrix6d::Zero(), core::Vector6d::Zero()),
          [&](const auto& range, System acc) {
            for (std::size_t i = range.begin(); i != range.end(); ++i) {
              const Eigen::Vector3d p = R * source[i] + T.translation;
              std::uint32_t idx;
              double d2;
              if (tree.knnSearch(p.data(), 1, &idx, &d2) != 1) continue;
              if (d2 > max_distance * max_distance || normals[idx].isZero()) continue;
              const Eigen::Vector3d& n = normals[idx];
              const double r = n.dot(p - target[idx]);
              core::Vector6d J;
              J << n, p.cross(n);
              acc.first += J * J.transpose();
              acc.second += J * r;
            }
            return acc;
          },
          [](System a, const System& b) {
            a.first += b.first;
            a.second += b.second;
            return a;
          });
      const core::Vector6d dx = sys.first.ldlt().solve(-sys.second);
      T = core::ExpSE3(dx) * T;
      if (dx.norm() < 1e-7) break;
    }
  }
  return T;
}

TEST(RealData, KittiOdometryAgreesWithAReferenceRegistration) {
  FIELDSLAM_REQUIRE_SHARED_DATA("kitti_scans/000005.bin");
  const std::vector<core::LidarScan> scans = ReadScanFolder("kitti_scans");
  ASSERT_EQ(scans.size(), 6u);
  LidarOdometry odometry(LidarOdometryOptions{});
  std::vector<core::SE3> poses;
  for (const auto& scan : scans) {
    const OdometryResult r = odometry.RegisterScan(scan);
    EXPECT_NE(r.status, ScanStatus::kPoorFit) << r.note;
    EXPECT_NE(r.status, ScanStatus::kSkipped) << r.note;
    poses.push_back(r.T_map_scan);
  }
  core::SE3 guess;
  double worst_mm = 0, worst_deg = 0;
  for (int k = 1; k < 6; ++k) {
    const auto target = testing::Positions(scans[k - 1]);
    std::vector<Eigen::Vector3d> source;
    const auto all = testing::Positions(scans[k]);
    for (std::size_t i = 0; i < all.size(); i += 2) {
      if (all[i].norm() > 2.0) source.push_back(all[i]);
    }
    const core::SE3 reference = ReferencePointToPlane(source, target, guess);
    guess = reference;
    const core::SE3 step = poses[k - 1].Inverse() * poses[k];
    const double mm = 1000 * TranslationError(step, reference);
    const double deg = RotationErrorDeg(step, reference);
    worst_mm = std::max(worst_mm, mm);
    worst_deg = std::max(worst_deg, deg);
    std::cout << "KITTI frame " << k - 1 << "->" << k << ": reference "
              << reference.translation.norm() << " m, odometry differs by " << mm << " mm, " << deg
              << " deg\n";
    EXPECT_LT(mm, 20.0) << "frame " << k;
    EXPECT_LT(deg, 0.1) << "frame " << k;
  }
  std::cout << "KITTI worst per-frame difference: " << worst_mm << " mm, " << worst_deg << " deg\n";
}

// --- The Ouster reference: the same kd-tree point-to-plane ICP as for KITTI, on frames deskewed
// with a continuous-time motion fitted to the registrations themselves. The sensor accelerates
// (imu.csv: about 0.4 g forward), so the body twist is taken linear in time through the
// interval velocities Log(T_k_k+1) / dt (constant acceleration; each 10 Hz sweep spans the
// interval to the next frame). A return at t after its frame's stamp t_k is mapped to the
// frame at t_k by Exp(t xi(t_k + t / 2)) (midpoint of a linear twist: exact to first order in
// the small rotation). Deskewing and registering alternate until the motions settle.
std::vector<Eigen::Vector3d> DeskewLinearTwist(const core::LidarScan& scan, double start_s,
                                               const std::vector<core::Vector6d>& interval_twists,
                                               double dt) {
  const std::size_t m = interval_twists.size();
  auto twist_at = [&](double tau) -> core::Vector6d {  // piecewise linear through midpoints
    if (m < 2) return interval_twists[0];
    const double u = tau / dt - 0.5;
    const double i = std::clamp(std::floor(u), 0.0, static_cast<double>(m - 2));
    const std::size_t j = static_cast<std::size_t>(i);
    return interval_twists[j] + (u - i) * (interval_twists[j + 1] - interval_twists[j]);
  };
  std::vector<Eigen::Vector3d> out;
  out.reserve(scan.points.size());
  for (const auto& p : scan.points) {
    const double t = 1e-9 * p.time_offset_ns;
    out.push_back(core::ExpSE3(t * twist_at(start_s + 0.5 * t)) * p.position.cast<double>());
  }
  return out;
}

std::vector<Eigen::Vector3d> ReferenceSource(const std::vector<Eigen::Vector3d>& all) {
  std::vector<Eigen::Vector3d> source;
  for (std::size_t i = 0; i < all.size(); i += 2) {
    if (all[i].norm() > 2.0) source.push_back(all[i]);
  }
  return source;
}

// T_k_k+1 of consecutive frames (stamped dt apart), deskewed as above.
std::vector<core::SE3> ReferenceDeskewedSteps(const std::vector<core::LidarScan>& scans) {
  const std::size_t n = scans.size();
  const double dt = core::ToSeconds(scans[1].stamp_ns - scans[0].stamp_ns);
  std::vector<core::SE3> steps(n - 1);
  for (int round = 0; round < 12; ++round) {
    std::vector<core::Vector6d> twists;
    for (const auto& step : steps) twists.push_back(core::LogSE3(step) / dt);
    std::vector<std::vector<Eigen::Vector3d>> frames(n);
    for (std::size_t k = 0; k < n; ++k) {
      frames[k] = DeskewLinearTwist(
          scans[k], core::ToSeconds(scans[k].stamp_ns - scans[0].stamp_ns), twists, dt);
    }
    double change_m = 0, change_deg = 0;
    for (std::size_t k = 1; k < n; ++k) {
      const core::SE3 T =
          ReferencePointToPlane(ReferenceSource(frames[k]), frames[k - 1], steps[k - 1]);
      change_m = std::max(change_m, TranslationError(T, steps[k - 1]));
      change_deg = std::max(change_deg, RotationErrorDeg(T, steps[k - 1]));
      steps[k - 1] = T;
    }
    std::cout << "ouster reference round " << round << ": motions changed by " << 1000 * change_m
              << " mm, " << change_deg << " deg\n";
    if (round > 0 && change_m < 1e-4 && change_deg < 1e-3) return steps;
  }
  ADD_FAILURE() << "the Ouster reference did not settle";
  return steps;
}

TEST(RealData, OusterOdometryWithDeskewAgreesWithAReferenceRegistration) {
  FIELDSLAM_REQUIRE_SHARED_DATA("ouster_moving/frame_000002.pcd");
  const std::vector<core::LidarScan> scans = ReadScanFolder("ouster_moving");
  ASSERT_EQ(scans.size(), 3u);
  for (const auto& scan : scans) ASSERT_TRUE(scan.has_point_time);
  const std::vector<core::SE3> reference = ReferenceDeskewedSteps(scans);
  // The SDK's own poses for these frames (an odometry result, printed for context only).
  const io::TrajectoryTable sdk = io::ReadKitti(
      test::SharedDataPath("ouster_moving/upstream/OS-1-128_v2.3.0_1024x10_lb_n3_poses_kitti.txt"));
  auto sdk_pose = [&](std::size_t k) {
    Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
    T.topRows<3>() = sdk.poses[k];
    return core::SE3::FromMatrix(T);
  };
  // The default (continuous-time deskew) is asserted; constant velocity and no deskew are
  // printed for comparison.
  for (const std::string mode : {"continuous_time", "constant_velocity", "off"}) {
    const bool deskew = mode != "off";
    LidarOdometryOptions options;
    options.preprocess.deskew = deskew;
    if (deskew) options.deskew_model = mode;
    const bool asserted = mode == LidarOdometryOptions().deskew_model;
    LidarOdometry odometry(options);
    std::vector<core::SE3> poses;
    for (const auto& scan : scans) {
      const OdometryResult r = odometry.RegisterScan(scan);
      EXPECT_TRUE(r.status == ScanStatus::kFirst || r.status == ScanStatus::kTracked) << r.note;
      EXPECT_EQ(r.deskewed, deskew && r.status != ScanStatus::kFirst);
      poses.push_back(r.T_map_scan);
    }
    for (std::size_t k = 1; k < scans.size(); ++k) {
      const core::SE3 step = poses[k - 1].Inverse() * poses[k];
      const double mm = 1000 * TranslationError(step, reference[k - 1]);
      const double deg = RotationErrorDeg(step, reference[k - 1]);
      const core::SE3 sdk_step = sdk_pose(k - 1).Inverse() * sdk_pose(k);
      std::cout << "ouster, deskew " << mode << ", frame " << k - 1 << "->" << k << ": reference "
                << reference[k - 1].translation.transpose() << " m, odometry "
                << step.translation.transpose() << " m, differs by " << mm << " mm, " << deg
                << " deg (SDK poses: " << 1000 * TranslationError(sdk_step, reference[k - 1])
                << " mm, " << RotationErrorDeg(sdk_step, reference[k - 1])
                << " deg from the reference)\n";
      if (asserted) {
        // 20 mm and 0.1 deg: the sensor accelerates by ~4 m/s^2, and only a deskew that
        // estimates each sweep's own motion (continuous time) stays within it (docs/LIDAR.md).
        EXPECT_LT(mm, 20.0) << "frame " << k;
        EXPECT_LT(deg, 0.1) << "frame " << k;
      }
    }
  }
}

// KITTI raw: the car brakes in traffic at 1.5-2.5 m/s (0.15-0.25 m per scan). Over one such
// step, the cars driving along with it and the ground rings (which repeat in the sensor frame)
// still overlap themselves and pull a scan-to-scan registration toward zero motion (the
// reference ICP above, from the identity, gives a quarter less path from consecutive pairs
// here); ten scans apart (1.5-2.4 m) they no longer do. So the odometry's path length is
// checked against that reference over ten-scan baselines, chord by chord.
TEST(RealData, KittiRawPathLengthAgreesWithALongBaselineReference) {
  FIELDSLAM_REQUIRE_SHARED_DATA("kitti_raw_excerpt/0000000029.bin");
  const std::vector<core::LidarScan> scans = ReadScanFolder("kitti_raw_excerpt");
  ASSERT_EQ(scans.size(), 30u);
  LidarOdometry odometry(LidarOdometryOptions{});
  std::vector<core::SE3> poses;
  double path_m = 0.0;
  for (const auto& scan : scans) {
    const OdometryResult r = odometry.RegisterScan(scan);
    EXPECT_NE(r.status, ScanStatus::kPoorFit) << r.note;
    if (!poses.empty()) path_m += (r.T_map_scan.translation - poses.back().translation).norm();
    poses.push_back(r.T_map_scan);
  }
  double chords_m = 0.0;
  for (const auto& [i, j] : {std::pair<int, int>{0, 10}, {10, 20}, {20, 29}}) {
    const core::SE3 odometry_chord = poses[i].Inverse() * poses[j];
    const core::SE3 reference = ReferencePointToPlane(ReferenceSource(testing::Positions(scans[j])),
                                                      testing::Positions(scans[i]), odometry_chord);
    const double ratio = odometry_chord.translation.norm() / reference.translation.norm();
    std::cout << "KITTI raw scans " << i << "->" << j << ": reference "
              << reference.translation.norm() << " m, odometry " << 100 * (ratio - 1) << " % off, "
              << 1000 * TranslationError(odometry_chord, reference) << " mm\n";
    EXPECT_NEAR(ratio, 1.0, 0.01) << "scans " << i << "->" << j;
    chords_m += reference.translation.norm();
  }
  // The drive is nearly straight (under 1 deg in all), so the path is the chords' sum plus the
  // per-scan jitter, which the bound also limits.
  std::cout << "KITTI raw path: odometry " << path_m << " m, reference chords " << chords_m
            << " m\n";
  EXPECT_NEAR(path_m / chords_m, 1.0, 0.01);
}

}  // namespace
}  // namespace fieldslam::frontends::lidar
