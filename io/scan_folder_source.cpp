#include "io/scan_folder_source.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <limits>
#include <map>
#include <system_error>

#include "core/error.hpp"
#include "core/strings.hpp"
#include "io/line_reader.hpp"
#include "io/merged_source.hpp"
#include "io/point_cloud_io.hpp"
#include "io/stamp_checker.hpp"

namespace fieldslam::io {
namespace fs = std::filesystem;
namespace {

constexpr core::Timestamp kRelativeTimeLimitNs = core::kNanosPerSecond;
const char* const kScanExtensions[] = {".pcd", ".ply", ".bin"};

bool IsDigit(char c) { return c >= '0' && c <= '9'; }

std::string Lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

bool IsScanExtension(const std::string& lower_ext) {
  return std::find(std::begin(kScanExtensions), std::end(kScanExtensions), lower_ext) !=
         std::end(kScanExtensions);
}

// Scan files of a folder by lower-case extension (regular, non-hidden files only).
std::map<std::string, std::vector<std::string>> ScanFilesByExtension(const fs::path& dir) {
  std::map<std::string, std::vector<std::string>> files;
  std::error_code ec;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const fs::path& p = it->path();
    std::error_code file_ec;
    if (!it->is_regular_file(file_ec)) continue;
    const std::string name = p.filename().string();
    if (name.empty() || name.front() == '.') continue;
    const std::string ext = Lower(p.extension().string());
    if (IsScanExtension(ext)) files[ext].push_back(p.string());
  }
  return files;
}

}  // namespace

bool NaturalLess(std::string_view a, std::string_view b) {
  std::size_t i = 0, j = 0;
  while (i < a.size() && j < b.size()) {
    if (IsDigit(a[i]) && IsDigit(b[j])) {
      const std::size_t a_begin = i, b_begin = j;
      while (i < a.size() && IsDigit(a[i])) ++i;
      while (j < b.size() && IsDigit(b[j])) ++j;
      std::string_view da = a.substr(a_begin, i - a_begin);
      std::string_view db = b.substr(b_begin, j - b_begin);
      const std::size_t a_zeros = std::min(da.find_first_not_of('0'), da.size() - 1);
      const std::size_t b_zeros = std::min(db.find_first_not_of('0'), db.size() - 1);
      const std::string_view va = da.substr(a_zeros), vb = db.substr(b_zeros);
      if (va.size() != vb.size()) return va.size() < vb.size();
      if (va != vb) return va < vb;
      if (a_zeros != b_zeros) return a_zeros < b_zeros;
      continue;
    }
    if (a[i] != b[j]) {
      return static_cast<unsigned char>(a[i]) < static_cast<unsigned char>(b[j]);
    }
    ++i;
    ++j;
  }
  return a.size() - i < b.size() - j;
}

bool LooksLikeScanFolder(const std::string& path) {
  std::error_code ec;
  return fs::is_directory(path, ec) && !ScanFilesByExtension(path).empty();
}

ScanFolderLayout FindScanFolderLayout(const std::string& path, const std::string& extension) {
  std::error_code ec;
  if (!fs::is_directory(path, ec)) core::ThrowNotFound(path, "scan folder does not exist");
  std::string wanted;
  if (!extension.empty() && extension != "auto") {
    wanted = Lower(extension.front() == '.' ? extension : "." + extension);
    if (!IsScanExtension(wanted)) {
      core::ThrowInvalidArgument("unknown scan extension '" + extension +
                                 "' (expected pcd, ply or bin)");
    }
  }
  auto files = ScanFilesByExtension(path);
  if (wanted.empty() && files.size() > 1) {
    std::string kinds;
    for (const auto& [ext, list] : files) {
      kinds += (kinds.empty() ? "" : ", ") + std::to_string(list.size()) + " " + ext;
    }
    core::ThrowInput(path, std::nullopt,
                     "scan folder mixes scan formats (" + kinds +
                         "); set dataset.scans.extension to the one to read");
  }
  if (wanted.empty() && files.size() == 1) wanted = files.begin()->first;
  if (wanted.empty() || files[wanted].empty()) {
    core::ThrowInput(path, std::nullopt,
                     "no " + (wanted.empty() ? std::string(".pcd, .ply or .bin") : wanted) +
                         " scans in this folder");
  }
  ScanFolderLayout layout;
  layout.folder = path;
  layout.extension = wanted;
  layout.scans = std::move(files[wanted]);
  std::sort(layout.scans.begin(), layout.scans.end(),
            [](const std::string& x, const std::string& y) {
              return NaturalLess(fs::path(x).filename().string(), fs::path(y).filename().string());
            });
  const fs::path times = fs::path(path) / "times.txt";
  if (fs::is_regular_file(times, ec)) layout.times_path = times.string();
  return layout;
}

std::vector<std::optional<core::Timestamp>> ReadScanFolderStamps(const ScanFolderLayout& layout,
                                                                 double scan_rate_hz,
                                                                 const core::LoggerPtr& logger) {
  std::vector<std::optional<core::Timestamp>> stamps;
  if (layout.times_path.empty()) {
    if (!(scan_rate_hz > 0.0) || !std::isfinite(scan_rate_hz)) {
      core::ThrowInvalidArgument("scan folder scan_rate_hz must be positive");
    }
    logger->Warn(layout.folder + ": no times.txt; scans stamped by index at " +
                 core::FormatDouble(scan_rate_hz) + " Hz");
    for (std::size_t k = 0; k < layout.scans.size(); ++k) {
      stamps.emplace_back(
          static_cast<core::Timestamp>(std::llround(static_cast<double>(k) * 1e9 / scan_rate_hz)));
    }
    return stamps;
  }
  LineReader reader(layout.times_path);
  StampChecker checker(layout.times_path, logger);
  std::string line;
  std::int64_t last_line = 0;
  while (reader.Next(line)) {
    const std::string_view text = core::Trim(line);
    if (text.empty() || text.front() == '#') continue;
    last_line = reader.line_number();
    if (stamps.size() == layout.scans.size()) {
      core::ThrowInput(layout.times_path, reader.line_number(),
                       "more stamps than scans: the folder holds " +
                           std::to_string(layout.scans.size()) + " " + layout.extension +
                           " scans, this is stamp " + std::to_string(stamps.size() + 1));
    }
    const auto nanos = core::ParseSecondsAsNanos(text);
    if (!nanos) {
      const auto real = core::ParseDouble(text);
      if (!real) {
        core::ThrowInput(
            layout.times_path, reader.line_number(),
            "expected a time in seconds, got '" + std::string(text.substr(0, 40)) + "'");
      }
      logger->Warn(layout.times_path + ":" + std::to_string(reader.line_number()) +
                   ": time is not finite or out of range; scan " + layout.scans[stamps.size()] +
                   " skipped");
      stamps.emplace_back(std::nullopt);
      continue;
    }
    stamps.emplace_back(checker.Accept(*nanos, reader.line_number())
                            ? std::optional<core::Timestamp>(*nanos)
                            : std::nullopt);
  }
  if (stamps.size() != layout.scans.size()) {
    core::ThrowInput(layout.times_path, last_line,
                     "fewer stamps than scans: " + std::to_string(stamps.size()) + " stamps for " +
                         std::to_string(layout.scans.size()) + " " + layout.extension +
                         " scans (first scan without a stamp: " +
                         fs::path(layout.scans[stamps.size()]).filename().string() + ")");
  }
  return stamps;
}

namespace {

// The scans of a folder, stamped in advance, opened one at a time.
class ScanFolderStream : public StampedStream {
 public:
  ScanFolderStream(ScanFolderLayout layout, std::vector<std::optional<core::Timestamp>> stamps,
                   core::LoggerPtr logger)
      : layout_(std::move(layout)), stamps_(std::move(stamps)), logger_(std::move(logger)) {}

  std::optional<core::Timestamp> PeekStamp() override {
    while (next_ < stamps_.size() && !stamps_[next_]) ++next_;  // warned when read
    if (next_ == stamps_.size()) return std::nullopt;
    return stamps_[next_];
  }
  void Skip() override {
    if (PeekStamp()) ++next_;
  }
  std::size_t SizeHint() const override { return layout_.scans.size(); }

  std::optional<core::Measurement> Take() override {
    const auto stamp = PeekStamp();
    if (!stamp) return std::nullopt;
    const std::string& path = layout_.scans[next_++];
    try {
      PointCloudReadOptions options;
      options.logger = logger_;
      auto scan = std::make_shared<core::LidarScan>(ReadPointCloud(path, options).scan);
      Rebase(path, *scan);
      scan->stamp_ns = *stamp;
      return core::Measurement(std::shared_ptr<const core::LidarScan>(std::move(scan)));
    } catch (const core::Error& e) {
      logger_->Warn(std::string(e.what()) + "; scan at " + std::to_string(*stamp) + " ns skipped");
      return std::nullopt;
    }
  }

 private:
  // Sweep-relative file times keep their offsets from the file's time zero (= the stamp).
  static void Rebase(const std::string& path, core::LidarScan& scan) {
    const core::Timestamp offset = scan.stamp_ns;
    if (!scan.has_point_time || std::abs(offset) >= kRelativeTimeLimitNs) return;
    for (auto& p : scan.points) {
      const core::Timestamp t = p.time_offset_ns + offset;
      if (t > std::numeric_limits<std::int32_t>::max() ||
          t < std::numeric_limits<std::int32_t>::min()) {
        core::ThrowInput(path, std::nullopt, "per-point time too far from the scan stamp");
      }
      p.time_offset_ns = static_cast<std::int32_t>(t);
    }
  }

  ScanFolderLayout layout_;
  std::vector<std::optional<core::Timestamp>> stamps_;
  core::LoggerPtr logger_;
  std::size_t next_ = 0;
};

}  // namespace

std::unique_ptr<MeasurementSource> OpenScanFolder(const std::string& path,
                                                  const ScanFolderSourceOptions& options,
                                                  core::LoggerPtr logger) {
  if (!logger) logger = core::NullLogger();
  ScanFolderLayout layout = FindScanFolderLayout(path, options.extension);
  auto stamps = ReadScanFolderStamps(layout, options.scan_rate_hz, logger);
  std::vector<std::unique_ptr<StampedStream>> streams;
  streams.push_back(
      std::make_unique<ScanFolderStream>(std::move(layout), std::move(stamps), logger));
  TimeWindow window;
  window.start_s = options.start_s;
  window.duration_s = options.duration_s;
  return std::make_unique<MergedSource>(std::move(streams), window);
}

}  // namespace fieldslam::io
