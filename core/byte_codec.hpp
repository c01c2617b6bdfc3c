#pragma once
/// Little-endian binary payloads: what the map file's sections hold (io/map_file.hpp) and what
/// frontends write into their own sections (Frontend::MapSections). Raw copies keep doubles
/// bit-exact, so a payload decoded and encoded again is the same bytes. Every platform this
/// builds on (x86-64, arm64) is little-endian.

#include <cstdint>
#include <cstring>
#include <string>
#include <utility>

#include "core/error.hpp"
#include "core/se3.hpp"

namespace fieldslam::core {

/// Appends values to a byte string.
class ByteWriter {
 public:
  /// Appends the bytes of a trivially copyable value.
  template <class T>
  void Put(const T& v) {
    char b[sizeof(T)];
    std::memcpy(b, &v, sizeof(T));
    bytes_.append(b, sizeof(T));
  }
  /// Appends a pose: 3 doubles t, 4 doubles q (x y z w).
  void PutPose(const SE3& T) {
    for (int i = 0; i < 3; ++i) Put(T.translation[i]);
    for (double q : {T.rotation.x(), T.rotation.y(), T.rotation.z(), T.rotation.w()}) Put(q);
  }
  /// Appends raw bytes.
  void Append(const std::string& bytes) { bytes_ += bytes; }
  const std::string& bytes() const { return bytes_; }
  std::string Take() { return std::move(bytes_); }

 private:
  std::string bytes_;
};

/// Reads values from a byte string; running out throws core::Error kInput naming `file` (and
/// the byte offset) and what was being read.
class ByteReader {
 public:
  /// `bytes` must outlive the reader.
  ByteReader(const std::string& bytes, std::string file) : bytes_(bytes), file_(std::move(file)) {}
  /// The next value of type T (`what` names it in the error).
  template <class T>
  T Get(const std::string& what) {
    Need(sizeof(T), what);
    T v;
    std::memcpy(&v, bytes_.data() + at_, sizeof(T));
    at_ += sizeof(T);
    return v;
  }
  /// The next `n` bytes.
  std::string Take(std::size_t n, const std::string& what) {
    Need(n, what);
    std::string s = bytes_.substr(at_, n);
    at_ += n;
    return s;
  }
  /// A pose written by ByteWriter::PutPose.
  SE3 Pose(const std::string& what) {
    SE3 T;
    for (int i = 0; i < 3; ++i) T.translation[i] = Get<double>(what);
    const double x = Get<double>(what), y = Get<double>(what), z = Get<double>(what);
    T.rotation = Eigen::Quaterniond(Get<double>(what), x, y, z);
    return T;
  }
  /// Bytes not read yet.
  std::size_t left() const { return bytes_.size() - at_; }
  bool done() const { return at_ == bytes_.size(); }
  /// Throws kInput with `message`, the file and the current offset.
  [[noreturn]] void Fail(const std::string& message) const {
    ErrorLocation loc;
    loc.file = file_;
    loc.byte_offset = static_cast<std::int64_t>(at_);
    throw Error(ErrorKind::kInput, loc, message);
  }

 private:
  void Need(std::size_t n, const std::string& what) const {
    if (left() < n)
      Fail(what + " truncated: " + std::to_string(n) + " bytes needed, " + std::to_string(left()) +
           " left");
  }
  const std::string& bytes_;
  std::string file_;
  std::size_t at_ = 0;
};

}  // namespace fieldslam::core
