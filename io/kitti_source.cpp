#include "io/kitti_source.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <system_error>

#include "core/error.hpp"
#include "core/strings.hpp"
#include "io/image_io.hpp"
#include "io/kitti_bin_io.hpp"
#include "io/line_reader.hpp"
#include "io/merged_source.hpp"
#include "io/stamp_checker.hpp"

namespace fieldslam::io {
namespace fs = std::filesystem;

KittiCalibration ReadKittiCalibration(const std::string& path) {
  KittiCalibration calib;
  LineReader reader(path);
  std::string line;
  while (reader.Next(line)) {
    const std::string_view text = core::Trim(line);
    if (text.empty() || text.front() == '#') continue;
    const std::size_t colon = text.find(':');
    if (colon == std::string_view::npos) {
      core::ThrowInput(path, reader.line_number(),
                       "expected a labeled row 'P0: <12 numbers>', got '" +
                           std::string(text.substr(0, 40)) + "'");
    }
    const std::string label(core::Trim(text.substr(0, colon)));
    if (label != "P0" && label != "P1" && label != "P2" && label != "P3" && label != "Tr" &&
        label != "Tr_velo_to_cam") {
      continue;  // R0_rect, Tr_imu_velo, ...: not used by the odometry readers
    }
    const auto values = core::Split(text.substr(colon + 1), " \t");
    if (values.size() != 12) {
      core::ThrowInput(path, reader.line_number(),
                       "row '" + label + "' has " + std::to_string(values.size()) +
                           " numbers, expected 12 (a 3x4 matrix, row-major)");
    }
    Eigen::Matrix<double, 3, 4> m;
    for (std::size_t k = 0; k < 12; ++k) {
      const auto v = core::ParseDouble(values[k]);
      if (!v || !std::isfinite(*v)) {
        core::ThrowInput(path, reader.line_number(),
                         "row '" + label + "' value " + std::to_string(k + 1) +
                             " is not a finite number: '" + std::string(values[k]) + "'");
      }
      m(static_cast<Eigen::Index>(k / 4), static_cast<Eigen::Index>(k % 4)) = *v;
    }
    if (label[0] == 'P') {
      calib.P[label[1] - '0'] = m;
    } else {
      calib.Tr = m;
    }
  }
  return calib;
}

core::SensorRigCalibration ToRigCalibration(const KittiCalibration& calib, int width, int height) {
  core::SensorRigCalibration rig;
  rig.body_frame = "cam0";
  rig.T_body_sensor["cam0"] = core::SE3::Identity();
  auto intrinsics = [&](const Eigen::Matrix<double, 3, 4>& P) {
    core::CameraIntrinsics c;
    c.fx = P(0, 0);
    c.fy = P(1, 1);
    c.cx = P(0, 2);
    c.cy = P(1, 2);
    c.width = width;
    c.height = height;
    c.distortion_model = core::DistortionModel::kNone;
    return c;
  };
  // P_i = K [I | t_i] in the rectified frame of cam0: the optical centre of camera i lies at
  // -t_i = -K^-1 P_i[:, 3] in cam0 coordinates.
  auto centre = [](const Eigen::Matrix<double, 3, 4>& P) -> Eigen::Vector3d {
    const Eigen::Matrix3d K = P.leftCols<3>();
    return -(K.inverse() * P.col(3));
  };
  auto usable = [](const std::optional<Eigen::Matrix<double, 3, 4>>& P) {
    return P && (*P)(0, 0) > 0.0 && (*P)(1, 1) > 0.0 && (*P)(2, 2) != 0.0;
  };
  if (usable(calib.P[0]) && usable(calib.P[1])) {
    core::StereoCalibration stereo;
    stereo.left = intrinsics(*calib.P[0]);
    stereo.right = intrinsics(*calib.P[1]);
    stereo.rectified = true;
    stereo.T_left_right =
        core::SE3(Eigen::Quaterniond::Identity(), centre(*calib.P[1]) - centre(*calib.P[0]));
    rig.T_body_sensor["cam1"] = stereo.T_left_right;
    rig.stereo = stereo;
  }
  if (calib.Tr) {
    Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
    T.topRows<3>() = *calib.Tr;
    rig.T_body_sensor["velodyne"] = core::SE3::FromMatrix(T);
  }
  return rig;
}

namespace {

bool IsDir(const fs::path& p) {
  std::error_code ec;
  return fs::is_directory(p, ec);
}
bool IsFile(const fs::path& p) {
  std::error_code ec;
  return fs::is_regular_file(p, ec);
}
bool IsSequence(const fs::path& p) {
  return IsFile(p / "calib.txt") || IsDir(p / "velodyne") || IsDir(p / "image_0");
}

// Files of `dir` with extension `ext` whose stem is a frame number, sorted by number.
std::vector<std::pair<std::int64_t, std::string>> NumberedFiles(const fs::path& dir,
                                                                const std::string& ext) {
  std::vector<std::pair<std::int64_t, std::string>> files;
  if (!IsDir(dir)) return files;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    if (entry.path().extension() != ext) continue;
    const auto number = core::ParseInt(entry.path().stem().string());
    if (number && *number >= 0) files.emplace_back(*number, entry.path().string());
  }
  std::sort(files.begin(), files.end());
  return files;
}

std::vector<fs::path> SequenceDirs(const fs::path& root) {
  std::vector<fs::path> out;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(root, ec)) {
    if (entry.is_directory() && IsSequence(entry.path())) out.push_back(entry.path());
  }
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace

bool LooksLikeKitti(const std::string& path) {
  const fs::path p(path);
  if (IsSequence(p)) return true;
  const fs::path root = IsDir(p / "sequences") ? p / "sequences" : p;
  return !SequenceDirs(root).empty();
}

KittiLayout FindKittiLayout(const std::string& path, const std::string& sequence) {
  const fs::path p(path);
  if (!fs::exists(p)) core::ThrowNotFound(path, "dataset folder does not exist");
  fs::path seq;
  if (IsSequence(p)) {
    seq = p;
  } else {
    const fs::path root = IsDir(p / "sequences") ? p / "sequences" : p;
    if (!sequence.empty()) {
      seq = root / sequence;
      if (!IsSequence(seq)) {
        core::ThrowNotFound(seq.string(), "KITTI sequence folder does not exist");
      }
    } else {
      const auto dirs = SequenceDirs(root);
      if (dirs.empty()) {
        core::ThrowNotFound(path,
                            "no KITTI sequence here (expected calib.txt, velodyne/ or "
                            "image_0/, or sequences/XX/ holding them)");
      }
      if (dirs.size() > 1) {
        core::ErrorLocation location;
        location.file = path;
        location.key = "dataset.kitti.sequence";
        throw core::Error(core::ErrorKind::kConfig, location,
                          std::to_string(dirs.size()) + " KITTI sequences here (" +
                              dirs.front().filename().string() + ", ...); choose one");
      }
      seq = dirs.front();
    }
  }
  KittiLayout layout;
  layout.sequence_dir = seq.string();
  if (IsFile(seq / "calib.txt")) layout.calib_path = (seq / "calib.txt").string();
  if (IsFile(seq / "times.txt")) layout.times_path = (seq / "times.txt").string();
  // poses/XX.txt beside sequences/: <root>/sequences/XX -> <root>/poses/XX.txt.
  const fs::path gt =
      seq.parent_path().parent_path() / "poses" / (seq.filename().string() + ".txt");
  if (seq.parent_path().filename() == "sequences" && IsFile(gt)) {
    layout.ground_truth_path = gt.string();
  }
  for (auto& [n, f] : NumberedFiles(seq / "velodyne", ".bin")) layout.scans.push_back(f);
  for (auto& [n, f] : NumberedFiles(seq / "image_0", ".png")) layout.left_images.push_back(f);
  if (IsDir(seq / "image_1")) layout.right_dir = (seq / "image_1").string();
  return layout;
}

std::optional<core::Timestamp> KittiClock::StampOf(std::int64_t frame) const {
  if (frame < 0) return std::nullopt;
  if (!from_times_file) {
    return static_cast<core::Timestamp>(
        std::llround(static_cast<double>(frame) * 1e9 / scan_rate_hz));
  }
  if (static_cast<std::size_t>(frame) >= times.size()) return std::nullopt;
  return times[static_cast<std::size_t>(frame)];
}

KittiClock ReadKittiClock(const KittiLayout& layout, double scan_rate_hz,
                          const core::LoggerPtr& logger) {
  if (!(scan_rate_hz > 0.0) || !std::isfinite(scan_rate_hz)) {
    core::ThrowInvalidArgument("KITTI scan_rate_hz must be positive");
  }
  KittiClock clock;
  clock.scan_rate_hz = scan_rate_hz;
  if (layout.times_path.empty()) {
    logger->Warn(layout.sequence_dir + ": no times.txt; frames stamped by index at " +
                 core::FormatDouble(scan_rate_hz) + " Hz");
    return clock;
  }
  clock.from_times_file = true;
  LineReader reader(layout.times_path);
  StampChecker checker(layout.times_path, logger);
  std::string line;
  while (reader.Next(line)) {
    const std::string_view text = core::Trim(line);
    if (text.empty()) continue;
    const auto seconds = core::ParseDouble(text);
    if (!seconds) {
      core::ThrowInput(layout.times_path, reader.line_number(),
                       "expected a time in seconds, got '" + std::string(text.substr(0, 40)) + "'");
    }
    const core::Timestamp stamp = core::FromSeconds(*seconds);
    if (!core::IsValidStamp(stamp)) {
      logger->Warn(layout.times_path + ":" + std::to_string(reader.line_number()) +
                   ": time is not finite; frame skipped");
      clock.times.emplace_back(std::nullopt);
      continue;
    }
    clock.times.emplace_back(checker.Accept(stamp, reader.line_number())
                                 ? std::optional<core::Timestamp>(stamp)
                                 : std::nullopt);
  }
  return clock;
}

namespace {

std::int64_t FrameOf(const std::string& file) {
  return core::ParseInt(fs::path(file).stem().string()).value_or(-1);
}

// Frames of one KITTI sensor folder, stamped by the sequence clock.
class KittiFrameStream : public StampedStream {
 public:
  KittiFrameStream(std::vector<std::string> files, std::shared_ptr<const KittiClock> clock,
                   core::LoggerPtr logger)
      : files_(std::move(files)), clock_(std::move(clock)), logger_(std::move(logger)) {}

  std::optional<core::Timestamp> PeekStamp() override {
    while (next_ < files_.size()) {
      const auto stamp = clock_->StampOf(FrameOf(files_[next_]));
      if (stamp) return stamp;
      logger_->Warn(files_[next_] + ": no usable stamp for this frame in times.txt; skipped");
      ++next_;
    }
    return std::nullopt;
  }
  void Skip() override {
    if (PeekStamp()) ++next_;
  }
  std::size_t SizeHint() const override { return files_.size(); }

 protected:
  // The file and stamp of the next frame, advancing; nullopt at the end.
  std::optional<std::pair<std::string, core::Timestamp>> Advance() {
    const auto stamp = PeekStamp();
    if (!stamp) return std::nullopt;
    return std::make_pair(files_[next_++], *stamp);
  }
  const core::LoggerPtr& logger() const { return logger_; }

 private:
  std::vector<std::string> files_;
  std::shared_ptr<const KittiClock> clock_;
  core::LoggerPtr logger_;
  std::size_t next_ = 0;
};

class KittiLidarStream : public KittiFrameStream {
 public:
  using KittiFrameStream::KittiFrameStream;
  std::optional<core::Measurement> Take() override {
    const auto next = Advance();
    if (!next) return std::nullopt;
    PointCloudReadOptions options;
    options.logger = logger();
    PointCloudReadResult read = ReadKittiBin(next->first, options);
    read.scan.stamp_ns = next->second;
    return core::Measurement(std::make_shared<const core::LidarScan>(std::move(read.scan)));
  }
};

class KittiStereoStream : public KittiFrameStream {
 public:
  KittiStereoStream(std::vector<std::string> files, std::string right_dir,
                    std::shared_ptr<const KittiClock> clock, core::LoggerPtr logger, bool decode)
      : KittiFrameStream(std::move(files), std::move(clock), std::move(logger)),
        right_dir_(std::move(right_dir)),
        decode_(decode) {}

  std::optional<core::Measurement> Take() override {
    const auto next = Advance();
    if (!next) return std::nullopt;
    auto frame = std::make_shared<core::StereoFrame>();
    frame->stamp_ns = next->second;
    frame->index = FrameOf(next->first);
    frame->left_path = next->first;
    frame->right_path = (fs::path(right_dir_) / fs::path(next->first).filename()).string();
    if (!IsFile(frame->right_path)) {
      logger()->Warn(frame->right_path + ": right image missing; stereo frame skipped");
      return std::nullopt;
    }
    if (decode_) {
      for (auto [path, image] : {std::make_pair(&frame->left_path, &frame->left),
                                 std::make_pair(&frame->right_path, &frame->right)}) {
        auto loaded = LoadGrayImage(*path);
        if (!loaded) {
          logger()->Warn(*path + ": unreadable or corrupt image; stereo frame skipped");
          return std::nullopt;
        }
        *image = std::move(*loaded);
      }
    }
    return core::Measurement(std::shared_ptr<const core::StereoFrame>(std::move(frame)));
  }

 private:
  std::string right_dir_;
  bool decode_;
};

}  // namespace

std::unique_ptr<MeasurementSource> OpenKitti(const std::string& path,
                                             const KittiSourceOptions& options,
                                             core::LoggerPtr logger) {
  if (!logger) logger = core::NullLogger();
  const KittiLayout layout = FindKittiLayout(path, options.sequence);
  auto clock =
      std::make_shared<const KittiClock>(ReadKittiClock(layout, options.scan_rate_hz, logger));
  std::vector<std::unique_ptr<StampedStream>> streams;
  if (options.lidar && !layout.scans.empty()) {
    // Without Tr the body is the Velodyne: trajectory_kitti.txt is then in its axes, not cam0's.
    if (!layout.calib_path.empty() && !ReadKittiCalibration(layout.calib_path).Tr) {
      logger->Warn(layout.calib_path +
                   ": no Tr (Velodyne to cam0) beside velodyne/: the LiDAR poses stay in the "
                   "Velodyne's axes, and trajectory_kitti.txt is not in cam0's as KITTI's "
                   "ground truth is");
    }
    streams.push_back(std::make_unique<KittiLidarStream>(layout.scans, clock, logger));
  }
  if (options.stereo && !layout.left_images.empty()) {
    if (layout.right_dir.empty()) {
      logger->Warn(layout.sequence_dir + ": image_0/ without image_1/; no stereo frames");
    } else {
      streams.push_back(std::make_unique<KittiStereoStream>(layout.left_images, layout.right_dir,
                                                            clock, logger, options.decode_images));
    }
  }
  TimeWindow window;
  window.start_s = options.start_s;
  window.duration_s = options.duration_s;
  return std::make_unique<MergedSource>(std::move(streams), window);
}

}  // namespace fieldslam::io
