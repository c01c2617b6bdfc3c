#pragma once
/// A StampedStream over rows parsed one at a time: the row after the last taken one is read
/// ahead (ReadNext), so PeekStamp knows its stamp; Take hands it out, Skip drops it.

#include <optional>
#include <utility>

#include "core/measurements.hpp"
#include "io/merged_source.hpp"

namespace fieldslam::io {

/// `Row` is a stamped measurement type (`stamp_ns`) that converts to core::Measurement.
template <typename Row>
class ReadAheadStream : public StampedStream {
 public:
  std::optional<core::Timestamp> PeekStamp() override {
    if (!next_ && !ended_) ReadNext();
    if (!next_) return std::nullopt;
    return next_->stamp_ns;
  }
  std::optional<core::Measurement> Take() override {
    PeekStamp();
    if (!next_) return std::nullopt;
    core::Measurement m(std::move(*next_));
    next_.reset();
    return m;
  }
  void Skip() override {
    PeekStamp();
    next_.reset();
  }

 protected:
  /// Parses the next usable row into Found(), or calls End() when the file has none left.
  virtual void ReadNext() = 0;
  void Found(Row row) { next_ = std::move(row); }
  void End() { ended_ = true; }

 private:
  std::optional<Row> next_;
  bool ended_ = false;
};

}  // namespace fieldslam::io
