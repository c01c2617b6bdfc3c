#include "io/cloud_builder.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <limits>

#include "core/error.hpp"
#include "core/strings.hpp"

namespace fieldslam::io {

std::size_t SizeOf(ScalarType type) {
  switch (type) {
    case ScalarType::kInt8:
    case ScalarType::kUInt8:
      return 1;
    case ScalarType::kInt16:
    case ScalarType::kUInt16:
      return 2;
    case ScalarType::kInt32:
    case ScalarType::kUInt32:
    case ScalarType::kFloat32:
      return 4;
    case ScalarType::kInt64:
    case ScalarType::kUInt64:
    case ScalarType::kFloat64:
      return 8;
  }
  return 1;
}

bool IsFloating(ScalarType type) {
  return type == ScalarType::kFloat32 || type == ScalarType::kFloat64;
}

namespace {

template <class T>
T Load(const unsigned char* bytes, bool big_endian) {
  unsigned char buffer[sizeof(T)];
  std::memcpy(buffer, bytes, sizeof(T));
  if (big_endian) std::reverse(buffer, buffer + sizeof(T));
  T value;
  std::memcpy(&value, buffer, sizeof(T));
  return value;
}

template <class T>
ScalarValue FromInteger(T v) {
  ScalarValue out;
  out.real = static_cast<double>(v);
  if constexpr (std::is_same_v<T, std::uint64_t>) {
    out.integer = v > static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max())
                      ? std::numeric_limits<std::int64_t>::max()
                      : static_cast<std::int64_t>(v);
  } else {
    out.integer = static_cast<std::int64_t>(v);
  }
  return out;
}

ScalarValue FromReal(double v) {
  ScalarValue out;
  out.real = v;
  out.integer = 0;
  return out;
}

}  // namespace

ScalarValue DecodeScalar(const unsigned char* b, ScalarType type, bool big_endian) {
  switch (type) {
    case ScalarType::kInt8:
      return FromInteger(Load<std::int8_t>(b, big_endian));
    case ScalarType::kUInt8:
      return FromInteger(Load<std::uint8_t>(b, big_endian));
    case ScalarType::kInt16:
      return FromInteger(Load<std::int16_t>(b, big_endian));
    case ScalarType::kUInt16:
      return FromInteger(Load<std::uint16_t>(b, big_endian));
    case ScalarType::kInt32:
      return FromInteger(Load<std::int32_t>(b, big_endian));
    case ScalarType::kUInt32:
      return FromInteger(Load<std::uint32_t>(b, big_endian));
    case ScalarType::kInt64:
      return FromInteger(Load<std::int64_t>(b, big_endian));
    case ScalarType::kUInt64:
      return FromInteger(Load<std::uint64_t>(b, big_endian));
    case ScalarType::kFloat32:
      return FromReal(static_cast<double>(Load<float>(b, big_endian)));
    case ScalarType::kFloat64:
      return FromReal(Load<double>(b, big_endian));
  }
  return {};
}

std::optional<ScalarValue> ParseScalar(std::string_view text, ScalarType type) {
  if (IsFloating(type)) {
    const auto v = core::ParseDouble(text);
    if (!v) return std::nullopt;
    return FromReal(type == ScalarType::kFloat32 ? static_cast<double>(static_cast<float>(*v))
                                                 : *v);
  }
  if (const auto i = core::ParseInt(text)) return FromInteger(*i);
  // Some writers print integers as "3.0"; accept integral reals.
  const auto v = core::ParseDouble(text);
  if (!v || !std::isfinite(*v) || std::floor(*v) != *v || std::fabs(*v) > 9.2e18) {
    return std::nullopt;
  }
  return FromInteger(static_cast<std::int64_t>(*v));
}

FieldRole RoleOfField(const std::string& field) {
  std::string name = field;
  for (auto& c : name) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (name == "x") return FieldRole::kX;
  if (name == "y") return FieldRole::kY;
  if (name == "z") return FieldRole::kZ;
  if (name == "intensity" || name == "reflectance" || name == "i" || name == "scalar_intensity") {
    return FieldRole::kIntensity;
  }
  if (name == "ring" || name == "scalar_ring") return FieldRole::kRing;
  if (name == "t" || name == "time" || name == "timestamp" || name == "scalar_t") {
    return FieldRole::kTime;
  }
  return FieldRole::kOther;
}

CloudBuilder::CloudBuilder(std::string path, bool has_ring, std::optional<ScalarType> time_type,
                           PointTimeUnit unit, std::size_t expected_points)
    : path_(std::move(path)), has_ring_(has_ring), time_type_(time_type), unit_(unit) {
  points_.reserve(expected_points);
  if (time_type_) times_ns_.reserve(expected_points);
}

void CloudBuilder::Add(double x, double y, double z, double intensity, const ScalarValue& ring,
                       const ScalarValue& time) {
  ++seen_;
  const float fx = static_cast<float>(x);
  const float fy = static_cast<float>(y);
  const float fz = static_cast<float>(z);
  if (!std::isfinite(fx) || !std::isfinite(fy) || !std::isfinite(fz)) {
    ++dropped_;
    return;
  }
  std::int64_t time_ns = 0;
  if (time_type_) {
    const bool floating = IsFloating(*time_type_);
    double scale = 1.0;  // value -> ns
    switch (unit_) {
      case PointTimeUnit::kAuto:
        scale = floating ? 1e9 : 1.0;
        break;
      case PointTimeUnit::kSeconds:
        scale = 1e9;
        break;
      case PointTimeUnit::kMicroseconds:
        scale = 1e3;
        break;
      case PointTimeUnit::kNanoseconds:
        scale = 1.0;
        break;
    }
    if (!floating && scale == 1.0) {
      time_ns = time.integer;
    } else {
      const double ns =
          std::round((floating ? time.real : static_cast<double>(time.integer)) * scale);
      if (!std::isfinite(ns) || std::fabs(ns) >= 9.2e18) {
        ++dropped_;
        return;
      }
      time_ns = static_cast<std::int64_t>(ns);
    }
    times_ns_.push_back(time_ns);
  }
  core::LidarPoint p;
  p.position = Eigen::Vector3f(fx, fy, fz);
  const float fi = static_cast<float>(intensity);
  p.intensity = std::isfinite(fi) ? fi : 0.0f;
  if (has_ring_) {
    p.ring = static_cast<std::uint16_t>(std::clamp<std::int64_t>(ring.integer, 0, 65535));
  }
  points_.push_back(p);
}

PointCloudReadResult CloudBuilder::Finish(const core::LoggerPtr& logger) {
  PointCloudReadResult result;
  result.points_in_file = seen_;
  result.dropped_non_finite = dropped_;
  result.scan.source = path_;
  result.scan.has_ring = has_ring_;
  result.scan.has_point_time = time_type_.has_value();
  if (time_type_ && !times_ns_.empty()) {
    const auto [lo, hi] = std::minmax_element(times_ns_.begin(), times_ns_.end());
    // Unsigned: the span of two arbitrary int64 stamps overflows a signed difference.
    const std::uint64_t span = static_cast<std::uint64_t>(*hi) - static_cast<std::uint64_t>(*lo);
    if (span > static_cast<std::uint64_t>(std::numeric_limits<std::int32_t>::max())) {
      core::ThrowInput(path_, std::nullopt,
                       "per-point times span " +
                           core::FormatDouble(static_cast<double>(span) * 1e-9) +
                           " s, more than the 2.1 s a sweep may last (wrong time unit?)");
    }
    result.scan.stamp_ns = *lo;
    for (std::size_t k = 0; k < points_.size(); ++k) {
      points_[k].time_offset_ns = static_cast<std::int32_t>(times_ns_[k] - *lo);
    }
  }
  result.scan.points = std::move(points_);
  if (dropped_ > 0 && logger) {
    logger->Warn(path_ + ": dropped " + std::to_string(dropped_) + " of " + std::to_string(seen_) +
                 " points with NaN/inf coordinates or time");
  }
  return result;
}

}  // namespace fieldslam::io
