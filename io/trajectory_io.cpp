#include "io/trajectory_io.hpp"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <Eigen/Geometry>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <iomanip>
#include <sstream>

#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "core/memory.hpp"
#include "core/strings.hpp"
#include "io/line_reader.hpp"

namespace fieldslam::io {

namespace {

constexpr std::array<const char*, 9> kTumColumns = {"stamp", "tx", "ty", "tz",        "qx",
                                                    "qy",    "qz", "qw", "accuracy_m"};
constexpr std::array<const char*, 8> kEurocColumns = {"timestamp_ns", "px", "py", "pz",
                                                      "qw",           "qx", "qy", "qz"};

/// The bytes of a file: memory-mapped when possible (no copy, page-cache backed), else read.
class FileText {
 public:
  explicit FileText(const std::string& path) {
    const int fd = ::open(path.c_str(), O_RDONLY);
    if (fd >= 0) {
      struct stat st {};
      if (::fstat(fd, &st) == 0 && S_ISREG(st.st_mode) && st.st_size > 0) {
        void* p =
            ::mmap(nullptr, static_cast<std::size_t>(st.st_size), PROT_READ, MAP_PRIVATE, fd, 0);
        if (p != MAP_FAILED) {
          map_ = p;
          size_ = static_cast<std::size_t>(st.st_size);
          ::madvise(map_, size_, MADV_SEQUENTIAL);
        }
      }
      ::close(fd);
    }
    if (map_ == nullptr) copy_ = ReadWholeFile(path);
  }
  ~FileText() {
    if (map_ != nullptr) ::munmap(map_, size_);
  }
  FileText(const FileText&) = delete;
  FileText& operator=(const FileText&) = delete;
  std::string_view view() const {
    return map_ != nullptr ? std::string_view(static_cast<const char*>(map_), size_)
                           : std::string_view(copy_);
  }

 private:
  static std::string ReadWholeFile(const std::string& path);
  void* map_ = nullptr;
  std::size_t size_ = 0;
  std::string copy_;
};

std::string FileText::ReadWholeFile(const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (f == nullptr) core::ThrowNotFound(path, "cannot open trajectory file");
  std::string text;
  if (std::fseek(f, 0, SEEK_END) == 0) {
    const long size = std::ftell(f);
    if (size > 0) text.reserve(static_cast<std::size_t>(size));
    std::fseek(f, 0, SEEK_SET);
  }
  std::array<char, 1 << 16> buf{};
  std::size_t n = 0;
  while ((n = std::fread(buf.data(), 1, buf.size(), f)) > 0) text.append(buf.data(), n);
  const bool failed = std::ferror(f) != 0;
  std::fclose(f);
  if (failed) {
    core::ErrorLocation loc;
    loc.file = path;
    throw core::Error(core::ErrorKind::kIo, loc, "read failed");
  }
  return text;
}

/// Calls `row(fields, line_no)` for every non-blank, non-comment line, fields split on any of
/// `delims` (runs of delimiters count once).
template <typename RowFn>
void ForEachRow(std::string_view text, const char* delims, RowFn&& row) {
  bool is_delim[256] = {};
  for (const char* d = delims; *d != '\0'; ++d) is_delim[static_cast<unsigned char>(*d)] = true;
  auto delim = [&is_delim](char c) { return is_delim[static_cast<unsigned char>(c)]; };
  std::vector<std::string_view> fields;
  fields.reserve(20);
  std::size_t pos = 0;
  std::int64_t line_no = 0;
  const std::string_view all = text;
  while (pos < all.size()) {
    std::size_t end = all.find('\n', pos);
    if (end == std::string_view::npos) end = all.size();
    std::string_view line = all.substr(pos, end - pos);
    pos = end + 1;
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    if (!line.empty() && line.front() == '#') continue;
    fields.clear();
    std::size_t s = 0;
    while (s < line.size()) {
      while (s < line.size() && delim(line[s])) ++s;
      if (s >= line.size()) break;
      std::size_t e = s;
      while (e < line.size() && !delim(line[e])) ++e;
      fields.push_back(line.substr(s, e - s));
      s = e;
    }
    if (fields.empty()) continue;
    row(fields, line_no);
  }
}

double ParseField(std::string_view f, const std::string& path, std::int64_t line,
                  const char* column) {
  std::string_view s = f;
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  double v = 0.0;
  const auto res = std::from_chars(s.data(), s.data() + s.size(), v);
  if (res.ec != std::errc() || res.ptr != s.data() + s.size()) {
    core::ThrowInput(
        path, line,
        std::string("column '") + column + "': cannot parse '" + std::string(f) + "' as a number");
  }
  if (!std::isfinite(v)) {
    core::ThrowInput(path, line,
                     std::string("column '") + column + "': non-finite value '" + std::string(f) +
                         "' (NaN/inf rows are rejected)");
  }
  return v;
}

void CheckColumns(std::size_t got, std::size_t expected, const std::string& path, std::int64_t line,
                  const std::string& layout) {
  if (got != expected) {
    core::ThrowInput(path, line,
                     "expected " + std::to_string(expected) + " columns (" + layout + "), found " +
                         std::to_string(got));
  }
}

/// Rotation matrix of (w, x, y, z) after normalization; counts and checks the norm.
Eigen::Matrix3d QuaternionRotation(double w, double x, double y, double z, const std::string& path,
                                   std::int64_t line, TrajectoryTable& table,
                                   std::int64_t& first_bad_line) {
  const double norm = std::sqrt(w * w + x * x + y * y + z * z);
  if (!(norm > 1e-9)) {
    core::ThrowInput(path, line, "quaternion has zero norm (expected a unit quaternion)");
  }
  if (std::abs(norm - 1.0) > kQuaternionNormTolerance) {
    if (table.renormalized_quaternions == 0) first_bad_line = line;
    ++table.renormalized_quaternions;
  }
  return Eigen::Quaterniond(w / norm, x / norm, y / norm, z / norm).toRotationMatrix();
}

void ReportRenormalized(const TrajectoryTable& table, std::int64_t first_bad_line,
                        const core::LoggerPtr& logger) {
  if (table.renormalized_quaternions == 0) return;
  logger->Warn(table.source + ": " + std::to_string(table.renormalized_quaternions) +
               " quaternion(s) not of unit norm (first at line " + std::to_string(first_bad_line) +
               "); normalized before use, as evo does");
}

// Duplicated or backward stamps are kept (evo keeps them) but said: association by stamp and
// per-second rates assume increasing time.
void ReportStampOrder(const TrajectoryTable& table, const core::LoggerPtr& logger) {
  std::size_t duplicated = 0, backward = 0;
  std::int64_t first_line = 0;
  for (std::size_t i = 1; i < table.stamps_ns.size(); ++i) {
    const bool dup = table.stamps_ns[i] == table.stamps_ns[i - 1];
    const bool back = table.stamps_ns[i] < table.stamps_ns[i - 1];
    if (!dup && !back) continue;
    duplicated += dup ? 1 : 0;
    backward += back ? 1 : 0;
    if (first_line == 0 && i < table.lines.size()) first_line = table.lines[i];
  }
  if (duplicated + backward == 0) return;
  logger->Warn(table.source + ":" + std::to_string(first_line) + ": " + std::to_string(duplicated) +
               " duplicated and " + std::to_string(backward) +
               " backward stamp(s) from here on; the rows are kept in file order, but matching "
               "by stamp and rates per second assume increasing time");
}

std::string FormatFixed(double v, int decimals) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.*f", decimals, v);
  return buf;
}

std::string FormatG17(double v) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.17g", v);
  return buf;
}

std::string FormatStampNs(core::Timestamp ns) {
  const bool negative = ns < 0;
  const std::uint64_t a =
      negative ? static_cast<std::uint64_t>(-(ns + 1)) + 1u : static_cast<std::uint64_t>(ns);
  char buf[48];
  std::snprintf(buf, sizeof(buf), "%s%llu.%09llu", negative ? "-" : "",
                static_cast<unsigned long long>(a / 1000000000u),
                static_cast<unsigned long long>(a % 1000000000u));
  return buf;
}

Eigen::Quaterniond RotationOf(const Pose34& p) {
  Eigen::Quaterniond q(Eigen::Matrix3d(p.leftCols<3>()));
  q.normalize();
  return q;
}

}  // namespace

const char* ToString(TrajectoryFormat format) {
  switch (format) {
    case TrajectoryFormat::kTum:
      return "tum";
    case TrajectoryFormat::kKitti:
      return "kitti";
    case TrajectoryFormat::kEuroc:
      return "euroc";
  }
  return "unknown";
}

TrajectoryFormat SniffTrajectoryFormat(const std::string& path) {
  LineReader reader(path);
  std::string line;
  while (reader.Next(line)) {
    const std::string_view text = core::Trim(line);
    if (text.empty() || text.front() == '#') continue;
    if (text.find(',') != std::string_view::npos) return TrajectoryFormat::kEuroc;
    const std::size_t columns = core::Split(text, " \t").size();
    if (columns == 12) return TrajectoryFormat::kKitti;
    if (columns == 8) return TrajectoryFormat::kTum;
    core::ThrowInput(path, reader.line_number(),
                     "trajectory row has " + std::to_string(columns) +
                         " columns: neither KITTI (12), TUM (8) nor EuRoC csv");
  }
  core::ThrowInput(path, std::nullopt, "trajectory file has no data rows");
}

TrajectoryFormat ParseTrajectoryFormat(const std::string& name) {
  if (name == "tum") return TrajectoryFormat::kTum;
  if (name == "kitti") return TrajectoryFormat::kKitti;
  if (name == "euroc") return TrajectoryFormat::kEuroc;
  core::ThrowInvalidArgument("unknown trajectory format '" + name +
                             "' (expected tum, kitti or euroc)");
}

core::Trajectory TrajectoryTable::ToTrajectory() const {
  core::Trajectory out(poses.size());
  for (std::size_t i = 0; i < poses.size(); ++i) {
    out[i].stamp_ns = stamps_ns.empty() ? 0 : stamps_ns[i];
    out[i].T_world_body =
        core::SE3(Eigen::Matrix3d(poses[i].leftCols<3>()), Eigen::Vector3d(poses[i].col(3)));
  }
  return out;
}

TrajectoryTable FromTrajectory(const core::Trajectory& trajectory, const std::string& name) {
  TrajectoryTable t;
  t.source = name;
  t.poses.resize(trajectory.size());
  t.stamps_s.resize(trajectory.size());
  t.stamps_ns.resize(trajectory.size());
  for (std::size_t i = 0; i < trajectory.size(); ++i) {
    const auto& p = trajectory[i];
    t.poses[i].leftCols<3>() = p.T_world_body.rotation.normalized().toRotationMatrix();
    t.poses[i].col(3) = p.T_world_body.translation;
    t.stamps_ns[i] = p.stamp_ns;
    t.stamps_s[i] = core::ToSeconds(p.stamp_ns);
  }
  return t;
}

namespace {

TrajectoryTable ParseTumText(std::string_view text, const std::string& name,
                             const core::LoggerPtr& logger) {
  TrajectoryTable t;
  t.source = name;
  t.format = TrajectoryFormat::kTum;
  const std::size_t expected_rows = text.size() / 50 + 1;  // TUM rows are >= ~50 bytes
  core::ReserveLarge(t.poses, expected_rows);
  core::ReserveLarge(t.stamps_s, expected_rows);
  core::ReserveLarge(t.stamps_ns, expected_rows);
  core::ReserveLarge(t.lines, expected_rows);
  std::size_t columns = 0;
  std::int64_t first_bad = 0;
  ForEachRow(text, " \t", [&](const std::vector<std::string_view>& f, std::int64_t line) {
    if (columns == 0) {
      if (f.size() != 8 && f.size() != 9) {
        core::ThrowInput(name, line,
                         "expected 8 columns (stamp tx ty tz qx qy qz qw) or 9 (with "
                         "accuracy_m), found " +
                             std::to_string(f.size()));
      }
      columns = f.size();
    }
    CheckColumns(
        f.size(), columns, name, line,
        columns == 8 ? "stamp tx ty tz qx qy qz qw" : "stamp tx ty tz qx qy qz qw accuracy_m");
    double v[9];
    for (std::size_t c = 0; c < columns; ++c) v[c] = ParseField(f[c], name, line, kTumColumns[c]);
    const auto ns = core::ParseSecondsAsNanos(f[0]);
    if (!ns) core::ThrowInput(name, line, "column 'stamp': not a time in seconds");
    Pose34 p;
    p.leftCols<3>() = QuaternionRotation(v[7], v[4], v[5], v[6], name, line, t, first_bad);
    p.col(3) << v[1], v[2], v[3];
    t.poses.push_back(p);
    t.stamps_s.push_back(v[0]);
    t.stamps_ns.push_back(*ns);
    t.lines.push_back(line);
    if (columns == 9) {
      if (v[8] < 0.0) core::ThrowInput(name, line, "column 'accuracy_m': negative accuracy");
      t.accuracy_m.push_back(v[8]);
    }
  });
  ReportRenormalized(t, first_bad, logger);
  ReportStampOrder(t, logger);
  return t;
}

}  // namespace

TrajectoryTable ParseTum(const std::string& text, const std::string& name,
                         const core::LoggerPtr& logger) {
  return ParseTumText(text, name, logger);
}

TrajectoryTable ReadTum(const std::string& path, const core::LoggerPtr& logger) {
  const FileText text(path);
  return ParseTumText(text.view(), path, logger);
}

TrajectoryTable ReadKitti(const std::string& path, const std::string& times_path,
                          const core::LoggerPtr& logger) {
  const FileText file(path);
  const std::string_view text = file.view();
  TrajectoryTable t;
  t.source = path;
  t.format = TrajectoryFormat::kKitti;
  std::size_t columns = 0;
  ForEachRow(text, " \t", [&](const std::vector<std::string_view>& f, std::int64_t line) {
    if (columns == 0) {
      if (f.size() != 12 && f.size() != 13) {
        core::ThrowInput(path, line,
                         "expected 12 columns (row-major 3x4 [R|t]) or 13 (frame index + 12), "
                         "found " +
                             std::to_string(f.size()));
      }
      columns = f.size();
    }
    CheckColumns(f.size(), columns, path, line,
                 columns == 12 ? "row-major 3x4 [R|t]" : "frame index + row-major 3x4 [R|t]");
    const std::size_t off = columns - 12;
    if (off == 1) {
      const double idx = ParseField(f[0], path, line, "frame");
      // The bound keeps the cast below defined (UBSan: 1e30 found by fuzz/targets).
      if (idx < 0 || idx != std::floor(idx) || idx >= 9.2e18) {
        core::ThrowInput(path, line, "column 'frame': expected a non-negative integer index");
      }
      t.frame_ids.push_back(static_cast<std::int64_t>(idx));
    }
    Pose34 p;
    static const char* kNames[12] = {"r00", "r01", "r02", "tx",  "r10", "r11",
                                     "r12", "ty",  "r20", "r21", "r22", "tz"};
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 4; ++c) {
        p(r, c) =
            ParseField(f[off + static_cast<std::size_t>(r * 4 + c)], path, line, kNames[r * 4 + c]);
      }
    }
    t.poses.push_back(p);
    t.lines.push_back(line);
  });
  if (!times_path.empty()) {
    const FileText times_file(times_path);
    const std::string_view times = times_file.view();
    ForEachRow(times, " \t", [&](const std::vector<std::string_view>& f, std::int64_t line) {
      CheckColumns(f.size(), 1, times_path, line, "one stamp in seconds");
      const double s = ParseField(f[0], times_path, line, "stamp");
      const auto ns = core::ParseSecondsAsNanos(f[0]);
      t.stamps_s.push_back(s);
      t.stamps_ns.push_back(ns ? *ns : core::FromSeconds(s));
    });
    if (t.stamps_s.size() != t.poses.size()) {
      core::ThrowInput(times_path, std::nullopt,
                       "times file has " + std::to_string(t.stamps_s.size()) +
                           " stamps but the pose file " + path + " has " +
                           std::to_string(t.poses.size()) + " poses");
    }
  }
  (void)logger;
  return t;
}

TrajectoryTable ReadEuroc(const std::string& path, const core::LoggerPtr& logger) {
  const FileText file(path);
  const std::string_view text = file.view();
  TrajectoryTable t;
  t.source = path;
  t.format = TrajectoryFormat::kEuroc;
  std::size_t columns = 0;
  std::int64_t first_bad = 0;
  ForEachRow(text, ", \t", [&](const std::vector<std::string_view>& f, std::int64_t line) {
    if (columns == 0) {
      if (f.size() < 8) {
        core::ThrowInput(path, line,
                         "expected at least 8 columns (timestamp_ns, px, py, pz, qw, qx, qy, "
                         "qz, ...), found " +
                             std::to_string(f.size()));
      }
      columns = f.size();
    }
    CheckColumns(f.size(), columns, path, line,
                 "timestamp_ns, px, py, pz, qw, qx, qy, qz, ... as on the first row");
    const auto ns = core::ParseInt(f[0]);
    if (!ns) core::ThrowInput(path, line, "column 'timestamp_ns': expected integer nanoseconds");
    double v[8];
    for (std::size_t c = 1; c < 8; ++c) v[c] = ParseField(f[c], path, line, kEurocColumns[c]);
    for (std::size_t c = 8; c < columns; ++c) (void)ParseField(f[c], path, line, "extra");
    Pose34 p;
    p.leftCols<3>() = QuaternionRotation(v[4], v[5], v[6], v[7], path, line, t, first_bad);
    p.col(3) << v[1], v[2], v[3];
    t.poses.push_back(p);
    // evo: float(ns) / 1e9, i.e. the nearest double of the integer divided by 1e9.
    t.stamps_s.push_back(static_cast<double>(*ns) / 1e9);
    t.stamps_ns.push_back(*ns);
    t.lines.push_back(line);
  });
  ReportRenormalized(t, first_bad, logger);
  ReportStampOrder(t, logger);
  return t;
}

TrajectoryTable ReadTrajectory(const std::string& path, TrajectoryFormat format,
                               const core::LoggerPtr& logger) {
  switch (format) {
    case TrajectoryFormat::kTum:
      return ReadTum(path, logger);
    case TrajectoryFormat::kKitti:
      return ReadKitti(path, "", logger);
    case TrajectoryFormat::kEuroc:
      return ReadEuroc(path, logger);
  }
  core::ThrowInvalidArgument("unknown trajectory format");
}

void WriteTum(const std::string& path, const TrajectoryTable& table) {
  if (!table.has_stamps()) {
    core::ThrowInvalidArgument("WriteTum: " + table.source + " has no time stamps");
  }
  std::string out;
  out.reserve(table.size() * 120 + 128);
  out += "# fieldslam trajectory (TUM): stamp_s tx ty tz qx qy qz qw";
  out += table.accuracy_m.empty() ? "\n" : " accuracy_m\n";
  for (std::size_t i = 0; i < table.size(); ++i) {
    const Eigen::Quaterniond q = RotationOf(table.poses[i]);
    out += table.stamps_ns.empty() ? FormatFixed(table.stamps_s[i], 9)
                                   : FormatStampNs(table.stamps_ns[i]);
    for (int c = 0; c < 3; ++c) out += " " + FormatG17(table.poses[i](c, 3));
    out += " " + FormatG17(q.x()) + " " + FormatG17(q.y()) + " " + FormatG17(q.z()) + " " +
           FormatG17(q.w());
    if (!table.accuracy_m.empty()) out += " " + FormatG17(table.accuracy_m[i]);
    out += "\n";
  }
  core::WriteFileAtomically(path, out);
}

void WriteKitti(const std::string& path, const TrajectoryTable& table) {
  std::string out;
  out.reserve(table.size() * 300);
  for (const auto& p : table.poses) {
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 4; ++c) {
        if (r + c > 0) out += " ";
        out += FormatG17(p(r, c));
      }
    }
    out += "\n";
  }
  core::WriteFileAtomically(path, out);
}

void WriteEuroc(const std::string& path, const TrajectoryTable& table) {
  if (!table.has_stamps()) {
    core::ThrowInvalidArgument("WriteEuroc: " + table.source + " has no time stamps");
  }
  std::string out = "#timestamp [ns], p_x [m], p_y [m], p_z [m], q_w [], q_x [], q_y [], q_z []\n";
  for (std::size_t i = 0; i < table.size(); ++i) {
    const Eigen::Quaterniond q = RotationOf(table.poses[i]);
    const core::Timestamp ns =
        table.stamps_ns.empty() ? core::FromSeconds(table.stamps_s[i]) : table.stamps_ns[i];
    out += std::to_string(ns);
    for (int c = 0; c < 3; ++c) out += "," + FormatG17(table.poses[i](c, 3));
    out += "," + FormatG17(q.w()) + "," + FormatG17(q.x()) + "," + FormatG17(q.y()) + "," +
           FormatG17(q.z()) + "\n";
  }
  core::WriteFileAtomically(path, out);
}

}  // namespace fieldslam::io
