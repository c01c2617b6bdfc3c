#include "io/rosbag_io.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <map>
#include <optional>

#include "core/error.hpp"
#include "io/file_bytes.hpp"

namespace fieldslam::io {

namespace {

constexpr char kMagic[] = "#ROSBAG V2.0\n";
constexpr std::size_t kMagicSize = sizeof(kMagic) - 1;
constexpr std::uint8_t kOpChunk = 0x05;
constexpr std::uint8_t kOpConnection = 0x07;
constexpr std::uint8_t kOpMessage = 0x02;

/// A bounds-checked little-endian view of the file's bytes.
class ByteReader {
 public:
  ByteReader(const std::string& path, const std::string& bytes) : path_(path), bytes_(bytes) {}

  std::uint32_t U32(std::size_t at) const {
    Need(at, 4, "a 4-byte length");
    std::uint32_t v = 0;
    for (int b = 3; b >= 0; --b) {
      v = (v << 8) | static_cast<unsigned char>(bytes_[at + static_cast<std::size_t>(b)]);
    }
    return v;
  }
  double F64(std::size_t at) const {
    Need(at, 8, "a float64");
    double v;
    std::memcpy(&v, bytes_.data() + at, 8);
    return v;
  }
  std::string Str(std::size_t at, std::size_t n) const {
    Need(at, n, "a " + std::to_string(n) + "-byte field");
    return bytes_.substr(at, n);
  }
  void Need(std::size_t at, std::size_t n, const std::string& what) const {
    if (at > bytes_.size() || n > bytes_.size() - at) {
      core::ThrowInputAtByte(path_, static_cast<std::int64_t>(at),
                             "truncated bag: expected " + what + ", the file ends at byte " +
                                 std::to_string(bytes_.size()));
    }
  }
  const std::string& path() const { return path_; }

 private:
  const std::string& path_;
  const std::string& bytes_;
};

/// One record: its header fields and where its data lies.
struct Record {
  std::map<std::string, std::string> fields;
  std::size_t data = 0;
  std::size_t data_size = 0;
  std::size_t offset = 0;
  std::uint8_t op = 0;
};

/// Reads the record at `at` (header fields parsed); advances `at` past it.
Record ReadRecord(const ByteReader& r, std::size_t& at, std::size_t end) {
  Record rec;
  rec.offset = at;
  const std::size_t header_len = r.U32(at);
  const std::size_t header = at + 4;
  r.Need(header, header_len, "a record header");
  for (std::size_t f = header; f < header + header_len;) {
    const std::size_t len = r.U32(f);
    const std::string field = r.Str(f + 4, len);
    const std::size_t eq = field.find('=');
    if (eq == std::string::npos || f + 4 + len > header + header_len) {
      core::ThrowInputAtByte(r.path(), static_cast<std::int64_t>(f),
                             "malformed bag record header field (expected name=value)");
    }
    rec.fields[field.substr(0, eq)] = field.substr(eq + 1);
    f += 4 + len;
  }
  rec.data_size = r.U32(header + header_len);
  rec.data = header + header_len + 4;
  if (rec.data > end || rec.data_size > end - rec.data) {
    core::ThrowInputAtByte(r.path(), static_cast<std::int64_t>(at),
                           "truncated bag record (its data runs past the end of its container)");
  }
  const auto op = rec.fields.find("op");
  if (op == rec.fields.end() || op->second.size() != 1) {
    core::ThrowInputAtByte(r.path(), static_cast<std::int64_t>(at),
                           "bag record without a one-byte 'op' field");
  }
  rec.op = static_cast<std::uint8_t>(op->second[0]);
  at = rec.data + rec.data_size;
  return rec;
}

std::uint32_t FieldU32(const ByteReader& r, const Record& rec, const std::string& name) {
  const auto it = rec.fields.find(name);
  if (it == rec.fields.end() || it->second.size() < 4) {
    core::ThrowInputAtByte(r.path(), static_cast<std::int64_t>(rec.offset),
                           "bag record without a 4-byte '" + name + "' field");
  }
  std::uint32_t v = 0;
  for (int b = 3; b >= 0; --b) {
    v = (v << 8) | static_cast<unsigned char>(it->second[static_cast<std::size_t>(b)]);
  }
  return v;
}

/// A message located in the file: connection, receive time, data range.
struct MessageRef {
  std::uint32_t conn = 0;
  std::uint64_t time = 0;  // receive time, sec << 32 | nsec
  std::size_t data = 0;
  std::size_t size = 0;
};

struct BagIndex {
  std::vector<std::uint32_t> conn_order;  // connection ids, first-seen order
  std::map<std::uint32_t, BagTopic> conns;
  std::vector<MessageRef> messages;
};

void AddConnection(const ByteReader& r, const std::string& bytes, const Record& rec,
                   BagIndex& index) {
  const std::uint32_t conn = FieldU32(r, rec, "conn");
  if (index.conns.count(conn)) return;
  BagTopic topic;
  const auto t = rec.fields.find("topic");
  if (t != rec.fields.end()) topic.name = t->second;
  // The data is a connection header: fields like a record header, without a length prefix.
  for (std::size_t f = rec.data; f + 4 <= rec.data + rec.data_size;) {
    const std::size_t len = r.U32(f);
    if (len > rec.data + rec.data_size - f - 4) break;
    const std::string field = bytes.substr(f + 4, len);
    if (field.rfind("type=", 0) == 0) topic.type = field.substr(5);
    f += 4 + len;
  }
  index.conns[conn] = topic;
  index.conn_order.push_back(conn);
}

BagIndex IndexBag(const std::string& path, const std::string& bytes) {
  const ByteReader r(path, bytes);
  if (bytes.compare(0, kMagicSize, kMagic) != 0) {
    core::ThrowInputAtByte(path, 0,
                           "not a ROS 1 bag of format 2.0 (expected the first line "
                           "'#ROSBAG V2.0')");
  }
  BagIndex index;
  std::size_t at = kMagicSize;
  while (at < bytes.size()) {
    const Record rec = ReadRecord(r, at, bytes.size());
    if (rec.op == kOpConnection) AddConnection(r, bytes, rec, index);
    if (rec.op != kOpChunk) continue;
    const auto c = rec.fields.find("compression");
    if (c == rec.fields.end() || c->second != "none") {
      core::ThrowInputAtByte(path, static_cast<std::int64_t>(rec.offset),
                             "bag chunk compressed with '" +
                                 (c == rec.fields.end() ? std::string("?") : c->second) +
                                 "'; only uncompressed chunks are read (run `rosbag "
                                 "decompress` on the bag first)");
    }
    for (std::size_t in = rec.data; in < rec.data + rec.data_size;) {
      const Record inner = ReadRecord(r, in, rec.data + rec.data_size);
      if (inner.op == kOpConnection) AddConnection(r, bytes, inner, index);
      if (inner.op != kOpMessage) continue;
      MessageRef m;
      m.conn = FieldU32(r, inner, "conn");
      const auto t = inner.fields.find("time");
      if (t == inner.fields.end() || t->second.size() != 8) {
        core::ThrowInputAtByte(path, static_cast<std::int64_t>(inner.offset),
                               "bag message record without an 8-byte 'time' field");
      }
      const std::uint64_t sec = FieldU32(r, inner, "time");
      std::uint64_t nsec = 0;
      for (int b = 7; b >= 4; --b) {
        nsec = (nsec << 8) | static_cast<unsigned char>(t->second[static_cast<std::size_t>(b)]);
      }
      m.time = (sec << 32) | nsec;
      m.data = inner.data;
      m.size = inner.data_size;
      index.messages.push_back(m);
    }
  }
  for (const auto& m : index.messages) {
    auto it = index.conns.find(m.conn);
    if (it != index.conns.end()) ++it->second.messages;
  }
  return index;
}

/// Whether a supported pose type has a child_frame_id string between its header and its pose;
/// nullopt for types that are not read.
std::optional<bool> HasChildFrameId(const std::string& type) {
  if (type == "geometry_msgs/PoseStamped" || type == "geometry_msgs/PoseWithCovarianceStamped") {
    return false;
  }
  if (type == "nav_msgs/Odometry" || type == "geometry_msgs/TransformStamped") return true;
  return std::nullopt;
}

std::string TopicList(const BagIndex& index) {
  std::string s;
  for (std::uint32_t c : index.conn_order) {
    const BagTopic& t = index.conns.at(c);
    s += (s.empty() ? "" : ", ") + t.name + " (" + t.type + ")";
  }
  return s.empty() ? "none" : s;
}

}  // namespace

std::vector<BagTopic> ListBagTopics(const std::string& path) {
  const std::string bytes = ReadFileBytes(path);
  const BagIndex index = IndexBag(path, bytes);
  std::vector<BagTopic> out;
  for (std::uint32_t c : index.conn_order) out.push_back(index.conns.at(c));
  return out;
}

TrajectoryTable ReadBagTrajectory(const std::string& path, const std::string& topic,
                                  const core::LoggerPtr& logger) {
  const std::string bytes = ReadFileBytes(path);
  const BagIndex index = IndexBag(path, bytes);
  std::vector<std::uint32_t> conns;
  std::string type;
  for (std::uint32_t c : index.conn_order) {
    if (index.conns.at(c).name != topic) continue;
    conns.push_back(c);
    type = index.conns.at(c).type;
  }
  if (conns.empty()) {
    core::ThrowInput(path, std::nullopt,
                     "no topic '" + topic + "' in the bag; its topics: " + TopicList(index));
  }
  const std::optional<bool> child = HasChildFrameId(type);
  if (!child) {
    core::ThrowInput(path, std::nullopt,
                     "topic '" + topic + "' has type " + type +
                         ", expected geometry_msgs/PoseStamped, PoseWithCovarianceStamped, "
                         "TransformStamped or nav_msgs/Odometry");
  }
  std::vector<MessageRef> msgs;
  for (const MessageRef& m : index.messages) {
    if (std::find(conns.begin(), conns.end(), m.conn) != conns.end()) msgs.push_back(m);
  }
  std::stable_sort(msgs.begin(), msgs.end(),
                   [](const MessageRef& a, const MessageRef& b) { return a.time < b.time; });

  const ByteReader r(path, bytes);
  TrajectoryTable table;
  table.source = path + ":" + topic;
  table.format = TrajectoryFormat::kTum;
  std::optional<core::Timestamp> first_bad;
  for (const MessageRef& m : msgs) {
    const auto at_byte = static_cast<std::int64_t>(m.data);
    if (m.size < 16) core::ThrowInputAtByte(path, at_byte, "message too short for a header");
    const std::uint64_t sec = r.U32(m.data + 4);
    const std::uint64_t nsec = r.U32(m.data + 8);
    std::size_t at = m.data + 16 + r.U32(m.data + 12);  // after frame_id
    if (*child) at += 4 + r.U32(at);                    // after child_frame_id
    if (at + 56 > m.data + m.size) {
      core::ThrowInputAtByte(path, at_byte, "message too short for a " + type);
    }
    double v[7];
    for (int k = 0; k < 7; ++k) v[k] = r.F64(at + 8 * static_cast<std::size_t>(k));
    const core::Timestamp ns = static_cast<core::Timestamp>(sec * 1000000000u + nsec);
    for (double x : v) {
      if (!std::isfinite(x)) {
        throw core::Error(core::ErrorKind::kInput,
                          core::ErrorLocation{path, std::nullopt, std::nullopt, at_byte, ns, topic},
                          "pose with a non-finite value");
      }
    }
    const double norm = std::sqrt(v[3] * v[3] + v[4] * v[4] + v[5] * v[5] + v[6] * v[6]);
    if (!(norm > 1e-9)) {
      throw core::Error(core::ErrorKind::kInput,
                        core::ErrorLocation{path, std::nullopt, std::nullopt, at_byte, ns, topic},
                        "quaternion has zero norm (expected a unit quaternion)");
    }
    if (std::abs(norm - 1.0) > kQuaternionNormTolerance) {
      if (!first_bad) first_bad = ns;
      ++table.renormalized_quaternions;
    }
    Pose34 p;
    p.leftCols<3>() =
        Eigen::Quaterniond(v[6] / norm, v[3] / norm, v[4] / norm, v[5] / norm).toRotationMatrix();
    p.col(3) << v[0], v[1], v[2];
    table.poses.push_back(p);
    table.stamps_ns.push_back(ns);
    table.stamps_s.push_back(static_cast<double>(sec) + static_cast<double>(nsec) * 1e-9);
  }
  if (table.poses.empty()) {
    core::ThrowInput(path, std::nullopt, "topic '" + topic + "' has no messages");
  }
  if (first_bad) {
    logger->Warn(table.source + ": " + std::to_string(table.renormalized_quaternions) +
                 " quaternion(s) not of unit norm (first at stamp " + std::to_string(*first_bad) +
                 " ns); normalized before use, as evo does");
  }
  return table;
}

}  // namespace fieldslam::io
