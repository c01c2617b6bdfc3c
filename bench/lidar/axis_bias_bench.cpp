// The LiDAR registration's bias along the direction of travel, with a perfect prediction: each
// scan of a simulated dataset is registered by LidarOdometry (the `lidar:` section of a config,
// with --set overrides) starting from the ground-truth motion since the previous scan, as a
// perfect IMU would predict it. Whatever the registration then adds to the true step is its own:
// in a scene that constrains the axis it stays near zero; along a canal's unobservable axis a
// biased solve of the weak modes shows as a signed sum far from zero.
//
//   axis_bias_bench --config configs/lidar_inertial.yaml --dataset SIM [--set lidar.k=v]... [-v]
//
// Prints the signed along-track error summed over the steps (m and % of the true path), the rms
// per-step error and the number of suspect scans; -v adds one line per step.
#include <cstdio>
#include <cstdlib>
#include <map>
#include <memory>
#include <string>
#include <variant>
#include <vector>

#include "core/config.hpp"
#include "core/se3.hpp"
#include "frontends/lidar/lidar_odometry.hpp"
#include "io/dataset.hpp"
#include "io/trajectory_io.hpp"

namespace {

namespace fs = fieldslam;

struct Args {
  std::string config, dataset;
  std::vector<fs::core::ConfigOverride> sets;
  bool verbose = false;
};

Args Parse(int argc, char** argv) {
  Args a;
  for (int i = 1; i < argc; ++i) {
    const std::string s = argv[i];
    const bool has_value = i + 1 < argc;
    if (s == "--config" && has_value) {
      a.config = argv[++i];
    } else if (s == "--dataset" && has_value) {
      a.dataset = argv[++i];
    } else if (s == "--set" && has_value) {
      a.sets.push_back(fs::core::ParseOverride(argv[++i]));
    } else if (s == "-v") {
      a.verbose = true;
    } else {
      a.dataset.clear();
      break;
    }
  }
  if (a.config.empty() || a.dataset.empty()) {
    std::fprintf(stderr, "usage: %s --config C --dataset SIM [--set lidar.k=v]... [-v]\n", argv[0]);
    std::exit(2);
  }
  return a;
}

int Run(const Args& a) {
  const auto options = fs::core::LoadConfigSection<fs::frontends::lidar::LidarOdometryOptions>(
      a.config, "lidar", a.sets);
  const fs::io::DatasetInfo info = fs::io::InspectDataset(a.dataset);
  const fs::core::SE3 T_body_lidar = info.calibration.BodySensor("lidar0").value();
  fs::io::DatasetOptions dataset_options;
  dataset_options.imu = dataset_options.gnss = dataset_options.stereo = false;
  auto source = fs::io::OpenDataset(a.dataset, dataset_options);
  std::vector<std::shared_ptr<const fs::core::LidarScan>> scans;
  while (auto m = source->Next()) {
    if (auto* s = std::get_if<std::shared_ptr<const fs::core::LidarScan>>(&*m)) {
      scans.push_back(*s);
    }
  }
  const fs::io::TrajectoryTable table = fs::io::ReadTum(a.dataset + "/groundtruth.tum");
  std::map<fs::core::Timestamp, fs::core::SE3> truth;  // T_world_lidar
  for (std::size_t i = 0; i < table.size(); ++i) {
    const Eigen::Matrix<double, 3, 4>& m = table.poses[i];
    truth[table.stamps_ns[i]] =
        fs::core::SE3(Eigen::Matrix3d(m.leftCols<3>()), m.col(3)) * T_body_lidar;
  }
  if (scans.size() < 2 || truth.empty()) {
    std::fprintf(stderr, "%s: needs LiDAR scans and groundtruth.tum\n", a.dataset.c_str());
    return 1;
  }
  const auto at = [&truth](fs::core::Timestamp stamp) {
    auto it = truth.lower_bound(stamp);
    if (it == truth.end()) --it;
    return it->second;
  };
  fs::frontends::lidar::LidarOdometry odometry{options};
  fs::core::SE3 last;
  double along_sum = 0.0, path = 0.0, sq_sum = 0.0;
  int suspect = 0, steps = 0;
  for (std::size_t k = 0; k < scans.size(); ++k) {
    fs::frontends::lidar::MotionPrediction prediction;
    fs::core::SE3 step_true;
    if (k > 0) {
      step_true = at(scans[k - 1]->stamp_ns).Inverse() * at(scans[k]->stamp_ns);
      prediction.T_previous_current = step_true;
    }
    const auto r = odometry.RegisterScan(*scans[k], prediction);
    if (k > 0) {
      const Eigen::Vector3d error =
          (last.Inverse() * r.T_map_scan).translation - step_true.translation;
      const double length = step_true.translation.norm();
      const double along = length > 1e-3 ? error.dot(step_true.translation / length) : 0.0;
      along_sum += along;
      path += length;
      sq_sum += error.squaredNorm();
      ++steps;
      suspect += r.suspect ? 1 : 0;
      if (a.verbose) {
        std::printf("%8.2f s  step %.3f m  along %+.4f m  |error| %.4f m  inliers %.3f%s\n",
                    1e-9 * static_cast<double>(scans[k]->stamp_ns - scans[0]->stamp_ns), length,
                    along, error.norm(), r.fit.inlier_ratio, r.suspect ? "  suspect" : "");
      }
    }
    last = r.T_map_scan;
  }
  std::printf(
      "%s: %d steps, along-track error sum %+.3f m of %.3f m (%+.2f %%), rms step error "
      "%.4f m, %d suspect\n",
      a.dataset.c_str(), steps, along_sum, path, path > 0 ? 100.0 * along_sum / path : 0.0,
      std::sqrt(sq_sum / std::max(steps, 1)), suspect);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return Run(Parse(argc, argv));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "axis_bias_bench: %s\n", e.what());
    return 1;
  }
}
