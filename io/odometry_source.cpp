#include "io/odometry_source.hpp"

#include <Eigen/Geometry>
#include <filesystem>
#include <system_error>
#include <vector>

#include "core/error.hpp"
#include "core/strings.hpp"
#include "io/asl_streams.hpp"
#include "io/line_reader.hpp"
#include "io/merged_source.hpp"
#include "io/position_log.hpp"
#include "io/stamp_checker.hpp"
#include "io/trajectory_io.hpp"

namespace fieldslam::io {
namespace fs = std::filesystem;
namespace {

[[noreturn]] void ThrowOption(const std::string& key, const std::string& what) {
  core::ErrorLocation location;
  location.key = "dataset.odometry." + key;
  throw core::Error(core::ErrorKind::kConfig, location, what);
}

std::string Resolve(const std::string& folder, const std::string& file, const std::string& key) {
  const fs::path p = fs::path(file).is_absolute() ? fs::path(file) : fs::path(folder) / file;
  std::error_code ec;
  if (!fs::is_regular_file(p, ec)) {
    ThrowOption(key, p.string() +
                         " does not exist (relative paths are taken from the dataset "
                         "folder " +
                         folder + ")");
  }
  return p.lexically_normal().string();
}

// The first data row of a text file names time, x, y and z columns (a position log).
bool LooksLikePositionLog(const fs::path& path) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) return false;
  const std::string ext = path.extension().string();
  if (ext != ".txt" && ext != ".csv") return false;
  LineReader reader(path.string());
  std::string line;
  while (reader.Next(line)) {
    const std::string_view text = core::Trim(line);
    if (text.empty() || text.front() == '#') continue;
    bool time = false, x = false, y = false, z = false;
    for (const auto& f : core::Split(text, ",; \t")) {
      std::string name(core::Trim(f));
      for (char& c : name) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
      time = time || name == "time" || name == "t" || name == "timestamp";
      x = x || name == "x";
      y = y || name == "y";
      z = z || name == "z";
    }
    return time && x && y && z;
  }
  return false;
}

// The GNSS file of a folder: gnss0/data.csv, mav0/gnss0/data.csv, or its only position log.
std::pair<std::string, std::string> FindGnss(const std::string& folder) {
  for (const char* asl : {"gnss0/data.csv", "mav0/gnss0/data.csv"}) {
    std::error_code ec;
    if (fs::is_regular_file(fs::path(folder) / asl, ec))
      return {(fs::path(folder) / asl).string(), "asl"};
  }
  std::vector<std::string> logs;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(folder, ec)) {
    if (LooksLikePositionLog(entry.path())) logs.push_back(entry.path().string());
  }
  if (logs.size() > 1) {
    core::ThrowInput(folder, std::nullopt,
                     std::to_string(logs.size()) +
                         " position logs (time, x, y, z) in the folder: name one with "
                         "dataset.odometry.gnss");
  }
  if (logs.empty()) return {};
  return {logs.front(), "position_log"};
}

// An ASL GNSS csv starts with a `#timestamp [ns],latitude` header or a 6-7 column row.
std::string GnssFormatOf(const std::string& path) {
  if (LooksLikePositionLog(path)) return "position_log";
  LineReader reader(path);
  std::string line;
  while (reader.Next(line)) {
    const std::string_view text = core::Trim(line);
    if (text.empty()) continue;
    if (text.front() == '#' && text.find("latitude") != std::string_view::npos) return "asl";
    if (text.front() == '#') continue;
    const std::size_t columns = core::Split(text, ",").size();
    if (columns == 6 || columns == 7) return "asl";
    break;
  }
  core::ThrowInput(path, reader.line_number(),
                   "neither a position log (header naming time, x, y, z) nor an ASL GNSS csv "
                   "(#timestamp [ns],latitude [deg],longitude [deg],altitude [m],...)");
}

// Measurements held in memory, in order.
class VectorStream : public StampedStream {
 public:
  explicit VectorStream(std::vector<core::Measurement> items) : items_(std::move(items)) {}
  std::optional<core::Timestamp> PeekStamp() override {
    if (next_ >= items_.size()) return std::nullopt;
    return core::StampOf(items_[next_]);
  }
  std::optional<core::Measurement> Take() override {
    if (next_ >= items_.size()) return std::nullopt;
    return items_[next_++];
  }
  void Skip() override { ++next_; }
  std::size_t SizeHint() const override { return items_.size(); }

 private:
  std::vector<core::Measurement> items_;
  std::size_t next_ = 0;
};

TrajectoryTable ReadOdometryTable(const OdometryDatasetLayout& layout,
                                  const core::LoggerPtr& logger) {
  TrajectoryTable table =
      layout.trajectory_format == "kitti"
          ? ReadKitti(layout.trajectory, layout.times, logger)
          : ReadTrajectory(layout.trajectory, ParseTrajectoryFormat(layout.trajectory_format),
                           logger);
  if (!table.has_stamps()) {
    core::ThrowInput(layout.trajectory, std::nullopt,
                     "the odometry has no time stamps: give a times file "
                     "(dataset.odometry.times, one stamp in s per line)");
  }
  return table;
}

std::vector<core::Measurement> PosesOf(const TrajectoryTable& table,
                                       const core::LoggerPtr& logger) {
  std::vector<core::Measurement> poses;
  poses.reserve(table.size());
  StampChecker order(table.source, logger);
  for (std::size_t i = 0; i < table.size(); ++i) {
    const core::Timestamp stamp = table.stamps_ns[i];
    const std::int64_t line = i < table.lines.size() ? table.lines[i] : 0;
    if (!order.Accept(stamp, line)) continue;
    core::OdometryPose p;
    p.stamp_ns = stamp;
    p.index = static_cast<std::int64_t>(i);
    p.t_odom_body = table.position(i);
    const Eigen::Matrix3d R = table.poses[i].leftCols<3>();
    p.q_odom_body = Eigen::Quaterniond(R).normalized().coeffs();
    poses.push_back(p);
  }
  return poses;
}

}  // namespace

OdometryDatasetLayout FindOdometryLayout(const std::string& folder,
                                         const OdometryDatasetOptions& options) {
  OdometryDatasetLayout layout;
  layout.folder = folder;
  if (options.trajectory.empty()) {
    ThrowOption("trajectory",
                "an odometry dataset needs the trajectory file of the odometry "
                "(TUM, KITTI poses with dataset.odometry.times, or EuRoC csv)");
  }
  if (options.gnss_clock != "same" && options.gnss_clock != "first_pose") {
    ThrowOption("gnss_clock", "unknown '" + options.gnss_clock + "' (expected same, first_pose)");
  }
  layout.trajectory = Resolve(folder, options.trajectory, "trajectory");
  layout.trajectory_format = ToString(SniffTrajectoryFormat(layout.trajectory));
  if (!options.times.empty()) layout.times = Resolve(folder, options.times, "times");
  if (layout.trajectory_format == "kitti" && layout.times.empty()) {
    ThrowOption("times", layout.trajectory +
                             " holds KITTI poses without stamps: name their times file "
                             "(one stamp in s per line, as KITTI's times.txt)");
  }
  if (!options.gnss.empty()) {
    layout.gnss = Resolve(folder, options.gnss, "gnss");
    layout.gnss_format = GnssFormatOf(layout.gnss);
  } else {
    std::tie(layout.gnss, layout.gnss_format) = FindGnss(folder);
  }
  return layout;
}

std::size_t CountOdometryPoses(const OdometryDatasetLayout& layout) {
  return CountDataLines(layout.trajectory);
}

std::unique_ptr<MeasurementSource> OpenOdometryDataset(const OdometryDatasetLayout& layout,
                                                       const OdometryDatasetOptions& options,
                                                       core::LoggerPtr logger) {
  if (!logger) logger = core::NullLogger();
  const TrajectoryTable table = ReadOdometryTable(layout, logger);
  std::vector<std::unique_ptr<StampedStream>> streams;
  std::vector<core::Measurement> poses = PosesOf(table, logger);
  const core::Timestamp first_pose = poses.empty() ? 0 : core::StampOf(poses.front());
  streams.push_back(std::make_unique<VectorStream>(std::move(poses)));
  if (options.gnss_enabled && layout.gnss_format == "position_log") {
    std::vector<core::GnssFix> fixes = ReadPositionLog(layout.gnss, 0.0, logger);
    const core::Timestamp shift = options.gnss_clock == "first_pose" && !fixes.empty()
                                      ? first_pose - fixes.front().stamp_ns
                                      : 0;
    std::vector<core::Measurement> items;
    items.reserve(fixes.size());
    for (auto& f : fixes) {
      f.stamp_ns += shift;
      items.emplace_back(f);
    }
    streams.push_back(std::make_unique<VectorStream>(std::move(items)));
  } else if (options.gnss_enabled && layout.gnss_format == "asl") {
    if (options.gnss_clock == "first_pose") {
      logger->Warn(layout.gnss +
                   ": dataset.odometry.gnss_clock first_pose applies to position logs; an ASL "
                   "GNSS csv is taken on the odometry's clock");
    }
    streams.push_back(OpenAslGnssStream(layout.gnss, logger));
  }
  TimeWindow window;
  window.start_s = options.start_s;
  window.duration_s = options.duration_s;
  return std::make_unique<MergedSource>(std::move(streams), window);
}

}  // namespace fieldslam::io
