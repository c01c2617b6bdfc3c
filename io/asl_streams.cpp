#include "io/asl_streams.hpp"

#include <cmath>
#include <filesystem>
#include <limits>

#include "core/error.hpp"
#include "io/asl_csv.hpp"
#include "io/line_reader.hpp"
#include "io/point_cloud_io.hpp"
#include "io/semantic_image_io.hpp"
#include "io/stamp_checker.hpp"

namespace fieldslam::io {

namespace {

constexpr core::Timestamp kRelativeTimeLimitNs = core::kNanosPerSecond;

/// Rows of a data.csv, one accepted row ahead (shared by both streams).
template <class Row>
class CsvStream : public StampedStream {
 public:
  CsvStream(const std::string& path, core::LoggerPtr logger)
      : reader_(path),
        checker_(path, logger),
        logger_(std::move(logger)),
        size_(CountDataLines(path)) {}

  std::optional<core::Timestamp> PeekStamp() override {
    if (!next_ && !ended_) ReadNext();
    if (!next_) return std::nullopt;
    return next_->stamp_ns;
  }
  void Skip() override {
    PeekStamp();
    next_.reset();
  }
  std::size_t SizeHint() const override { return size_; }

 protected:
  /// Parses the current row into `row`; false skips it (after a warning).
  virtual bool Parse(const std::vector<std::string_view>& cells, Row& row) = 0;
  virtual std::size_t columns() const = 0;
  virtual const char* what() const = 0;

  std::optional<Row> TakeRow() {
    PeekStamp();
    std::optional<Row> r = std::move(next_);
    next_.reset();
    return r;
  }

  LineReader reader_;
  StampChecker checker_;
  core::LoggerPtr logger_;

 private:
  void ReadNext() {
    std::vector<std::string_view> cells;
    while (NextRow(reader_, columns(), what(), cells, line_)) {
      Row row;
      row.stamp_ns = ParseStamp(reader_, cells[0]);
      if (!Parse(cells, row)) continue;
      if (!checker_.Accept(row.stamp_ns, reader_.line_number())) continue;
      next_ = std::move(row);
      return;
    }
    ended_ = true;
  }

  std::size_t size_;
  std::string line_;
  std::optional<Row> next_;
  bool ended_ = false;
};

struct ScanRow {
  core::Timestamp stamp_ns = 0;
  std::string file;
};

// Rows `timestamp, filename` naming files in data_dir (scans, images).
class FileRowStream : public CsvStream<ScanRow> {
 public:
  FileRowStream(const std::string& csv, std::string data_dir, core::LoggerPtr logger)
      : CsvStream(csv, std::move(logger)), data_dir_(std::move(data_dir)) {}

 protected:
  bool Parse(const std::vector<std::string_view>& cells, ScanRow& row) override {
    row.file = std::string(cells[1]);
    return true;
  }
  std::size_t columns() const override { return 2; }
  const char* what() const override { return "timestamp [ns], filename"; }
  std::string PathOf(const ScanRow& row) const {
    return (std::filesystem::path(data_dir_) / row.file).string();
  }

 private:
  std::string data_dir_;
};

class LidarStream : public FileRowStream {
 public:
  using FileRowStream::FileRowStream;

  std::optional<core::Measurement> Take() override {
    const auto row = TakeRow();
    if (!row) return std::nullopt;
    const std::string path = PathOf(*row);
    try {
      PointCloudReadOptions options;
      options.logger = logger_;
      PointCloudReadResult r = ReadPointCloud(path, options);
      auto scan = std::make_shared<core::LidarScan>(std::move(r.scan));
      // The reader measures point times from the earliest point; when the file's times are
      // offsets from the row's stamp, re-base them onto it so the scan keeps the row's stamp.
      const core::Timestamp offset = scan->stamp_ns;
      if (scan->has_point_time && std::abs(offset) < kRelativeTimeLimitNs) {
        for (auto& p : scan->points) {
          const core::Timestamp t = p.time_offset_ns + offset;
          if (t > std::numeric_limits<std::int32_t>::max() ||
              t < std::numeric_limits<std::int32_t>::min()) {
            core::ThrowInput(path, std::nullopt, "per-point time too far from the row stamp");
          }
          p.time_offset_ns = static_cast<std::int32_t>(t);
        }
      }
      scan->stamp_ns = row->stamp_ns;
      return core::Measurement(std::shared_ptr<const core::LidarScan>(std::move(scan)));
    } catch (const core::Error& e) {
      logger_->Warn(std::string(e.what()) + "; scan at " + std::to_string(row->stamp_ns) +
                    " ns skipped");
      return std::nullopt;
    }
  }
};

// One image per data.csv row (label or colour images): `Image` is the measurement type and
// `read` decodes one file into it (throwing core::Error naming the file).
template <class Image, Image (*read)(const std::string&, core::Timestamp)>
class ImageStream : public FileRowStream {
 public:
  ImageStream(const std::string& csv, std::string data_dir, bool decode, const char* kind,
              core::LoggerPtr logger)
      : FileRowStream(csv, std::move(data_dir), std::move(logger)), decode_(decode), kind_(kind) {}

  std::optional<core::Measurement> Take() override {
    const auto row = TakeRow();
    if (!row) return std::nullopt;
    const std::string path = PathOf(*row);
    if (!decode_) {
      auto image = std::make_shared<Image>();
      image->stamp_ns = row->stamp_ns;
      image->path = path;
      return core::Measurement(std::shared_ptr<const Image>(std::move(image)));
    }
    try {
      return core::Measurement(std::make_shared<const Image>(read(path, row->stamp_ns)));
    } catch (const core::Error& e) {
      logger_->Warn(std::string(e.what()) + "; " + kind_ + " at " + std::to_string(row->stamp_ns) +
                    " ns skipped");
      return std::nullopt;
    }
  }

 private:
  bool decode_;
  const char* kind_;
};

using LabelStream = ImageStream<core::LabelImage, &ReadLabelImage>;
using ColorStream = ImageStream<core::ColorImage, &ReadColorImage>;

class GnssStream : public CsvStream<core::GnssFix> {
 public:
  using CsvStream::CsvStream;

  std::optional<core::Measurement> Take() override {
    auto fix = TakeRow();
    if (!fix) return std::nullopt;
    return core::Measurement(*fix);
  }

 protected:
  bool Parse(const std::vector<std::string_view>& cells, core::GnssFix& fix) override {
    double v[5];
    for (std::size_t k = 0; k < 5; ++k) v[k] = ParseCell(reader_, cells, k + 1);
    const bool finite = std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]) &&
                        std::isfinite(v[3]) && std::isfinite(v[4]);
    if (!finite || v[3] < 0.0 || v[4] < 0.0 || std::abs(v[0]) > 90.0 || std::abs(v[1]) > 180.0) {
      logger_->Warn(reader_.path() + ":" + std::to_string(reader_.line_number()) +
                    ": GNSS fix with non-finite or impossible values; fix skipped");
      return false;
    }
    fix.latitude_deg = v[0];
    fix.longitude_deg = v[1];
    fix.altitude_m = v[2];
    fix.horizontal_accuracy_m = v[3];
    fix.vertical_accuracy_m = v[4];
    if (cells.size() > 6) {
      const double n = ParseCell(reader_, cells, 6);
      if (!(n >= 0.0 && n <= 1000.0) || n != std::floor(n)) {
        logger_->Warn(reader_.path() + ":" + std::to_string(reader_.line_number()) +
                      ": GNSS fix with an impossible satellite count; fix skipped");
        return false;
      }
      fix.num_satellites = static_cast<int>(n);
    }
    return true;
  }
  std::size_t columns() const override { return 6; }
  const char* what() const override {
    return "timestamp [ns], latitude [deg], longitude [deg], altitude [m], horizontal and "
           "vertical accuracy [m]";
  }
};

}  // namespace

std::unique_ptr<StampedStream> OpenAslLidarStream(const std::string& csv_path,
                                                  const std::string& data_dir,
                                                  core::LoggerPtr logger) {
  return std::make_unique<LidarStream>(csv_path, data_dir,
                                       logger ? std::move(logger) : core::NullLogger());
}

std::unique_ptr<StampedStream> OpenAslGnssStream(const std::string& csv_path,
                                                 core::LoggerPtr logger) {
  return std::make_unique<GnssStream>(csv_path, logger ? std::move(logger) : core::NullLogger());
}

std::unique_ptr<StampedStream> OpenAslLabelStream(const std::string& csv_path,
                                                  const std::string& data_dir, bool decode_images,
                                                  core::LoggerPtr logger) {
  return std::make_unique<LabelStream>(csv_path, data_dir, decode_images, "label image",
                                       logger ? std::move(logger) : core::NullLogger());
}

std::unique_ptr<StampedStream> OpenAslColorStream(const std::string& csv_path,
                                                  const std::string& data_dir, bool decode_images,
                                                  core::LoggerPtr logger) {
  return std::make_unique<ColorStream>(csv_path, data_dir, decode_images, "colour image",
                                       logger ? std::move(logger) : core::NullLogger());
}

}  // namespace fieldslam::io
