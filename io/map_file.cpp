#include "io/map_file.hpp"

#include <zlib.h>

#include <cstring>

#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "io/file_bytes.hpp"

namespace fieldslam::io {

namespace {

constexpr char kMagic[8] = {'F', 'S', 'L', 'M', 'A', 'P', '\0', '\0'};
constexpr std::size_t kKeyframeBytes = 2 * 8 + (3 + 4 + 36) * 8;
constexpr std::size_t kGeoreferenceBytes = (3 + 7) * 8;

// Little-endian on every platform this builds on (x86-64, arm64); raw copies keep the doubles
// bit-exact, so a map read and written again is the same file.
template <class T>
void Put(std::string& out, const T& v) {
  char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  out.append(b, sizeof(T));
}

void PutPose(std::string& out, const core::SE3& T) {
  for (int i = 0; i < 3; ++i) Put(out, T.translation[i]);
  for (double q : {T.rotation.x(), T.rotation.y(), T.rotation.z(), T.rotation.w()}) Put(out, q);
}

std::uint32_t Crc(const std::string& payload) {
  return static_cast<std::uint32_t>(
      crc32_z(0L, reinterpret_cast<const Bytef*>(payload.data()), payload.size()));
}

class Reader {
 public:
  Reader(const std::string& bytes, std::string file) : bytes_(bytes), file_(std::move(file)) {}
  template <class T>
  T Get(const std::string& what) {
    Need(sizeof(T), what);
    T v;
    std::memcpy(&v, bytes_.data() + at_, sizeof(T));
    at_ += sizeof(T);
    return v;
  }
  std::string Take(std::size_t n, const std::string& what) {
    Need(n, what);
    std::string s = bytes_.substr(at_, n);
    at_ += n;
    return s;
  }
  core::SE3 Pose(const std::string& what) {
    core::SE3 T;
    for (int i = 0; i < 3; ++i) T.translation[i] = Get<double>(what);
    const double x = Get<double>(what), y = Get<double>(what), z = Get<double>(what);
    T.rotation = Eigen::Quaterniond(Get<double>(what), x, y, z);
    return T;
  }
  bool done() const { return at_ == bytes_.size(); }
  [[noreturn]] void Fail(const std::string& message) const {
    core::ErrorLocation loc;
    loc.file = file_;
    loc.byte_offset = static_cast<std::int64_t>(at_);
    throw core::Error(core::ErrorKind::kInput, loc, message);
  }

 private:
  void Need(std::size_t n, const std::string& what) const {
    if (bytes_.size() - at_ < n)
      Fail(what + " truncated: " + std::to_string(n) + " bytes needed, " +
           std::to_string(bytes_.size() - at_) + " left");
  }
  const std::string& bytes_;
  std::string file_;
  std::size_t at_ = 0;
};

std::string KeyframesPayload(const std::vector<MapKeyframe>& keyframes) {
  std::string p;
  Put(p, static_cast<std::uint64_t>(keyframes.size()));
  for (const MapKeyframe& k : keyframes) {
    Put(p, k.id);
    Put(p, k.stamp_ns);
    PutPose(p, k.T_world_body);
    for (int r = 0; r < 6; ++r)
      for (int c = 0; c < 6; ++c) Put(p, k.covariance(r, c));
  }
  return p;
}

std::vector<MapKeyframe> DecodeKeyframes(const std::string& payload, const std::string& file) {
  Reader r(payload, file + " section 'keyframes'");
  const auto n = r.Get<std::uint64_t>("section 'keyframes'");
  // The count is untrusted: compare by division, so a huge one cannot wrap the product.
  if ((payload.size() - 8) % kKeyframeBytes != 0 || n != (payload.size() - 8) / kKeyframeBytes)
    r.Fail("declares " + std::to_string(n) + " keyframes of " + std::to_string(kKeyframeBytes) +
           " bytes each but holds " + std::to_string(payload.size() - 8) + " bytes of them");
  std::vector<MapKeyframe> out(n);
  for (MapKeyframe& k : out) {
    k.id = r.Get<std::int64_t>("keyframe");
    k.stamp_ns = r.Get<std::int64_t>("keyframe");
    k.T_world_body = r.Pose("keyframe");
    for (int row = 0; row < 6; ++row)
      for (int c = 0; c < 6; ++c) k.covariance(row, c) = r.Get<double>("keyframe");
  }
  return out;
}

MapGeoreference DecodeGeoreference(const std::string& payload, const std::string& file) {
  Reader r(payload, file + " section 'georeference'");
  if (payload.size() != kGeoreferenceBytes)
    r.Fail("holds " + std::to_string(payload.size()) + " bytes, not " +
           std::to_string(kGeoreferenceBytes));
  MapGeoreference g;
  g.origin.latitude_deg = r.Get<double>("georeference");
  g.origin.longitude_deg = r.Get<double>("georeference");
  g.origin.altitude_m = r.Get<double>("georeference");
  g.T_geo_world = r.Pose("georeference");
  return g;
}

}  // namespace

std::string EncodeMap(const SavedMap& map) {
  std::map<std::string, std::string> sections = map.other_sections;
  sections["keyframes"] = KeyframesPayload(map.keyframes);
  if (map.georeference) {
    std::string p;
    Put(p, map.georeference->origin.latitude_deg);
    Put(p, map.georeference->origin.longitude_deg);
    Put(p, map.georeference->origin.altitude_m);
    PutPose(p, map.georeference->T_geo_world);
    sections["georeference"] = p;
  }
  std::string out(kMagic, sizeof(kMagic));
  Put(out, kMapFormatVersion);
  Put(out, static_cast<std::uint32_t>(sections.size()));
  for (const auto& [name, payload] : sections) {  // by name: the same map, the same bytes
    Put(out, static_cast<std::uint32_t>(name.size()));
    out += name;
    Put(out, static_cast<std::uint64_t>(payload.size()));
    Put(out, Crc(payload));
    out += payload;
  }
  return out;
}

SavedMap DecodeMap(const std::string& bytes, const std::string& name) {
  Reader r(bytes, name);
  if (r.Take(sizeof(kMagic), "header") != std::string(kMagic, sizeof(kMagic)))
    r.Fail("not a fieldslam map (no FSLMAP header)");
  const auto version = r.Get<std::uint32_t>("header");
  if (version > kMapFormatVersion)
    r.Fail("map format version " + std::to_string(version) + " is newer than this fieldslam " +
           "reads (" + std::to_string(kMapFormatVersion) + ")");
  const auto count = r.Get<std::uint32_t>("header");
  SavedMap map;
  bool have_keyframes = false;
  for (std::uint32_t i = 0; i < count; ++i) {
    const std::string where = "section " + std::to_string(i + 1) + " of " + std::to_string(count);
    const auto name_size = r.Get<std::uint32_t>(where + " (its name)");
    const std::string section = r.Take(name_size, where + " (its name)");
    const std::string label = "section '" + section + "'";
    const auto size = r.Get<std::uint64_t>(label);
    const auto crc = r.Get<std::uint32_t>(label);
    const std::string payload = r.Take(size, label);
    if (Crc(payload) != crc) r.Fail(label + ": checksum mismatch (the file is corrupt)");
    if (section == "keyframes") {
      map.keyframes = DecodeKeyframes(payload, name);
      have_keyframes = true;
    } else if (section == "georeference") {
      map.georeference = DecodeGeoreference(payload, name);
    } else {
      map.other_sections[section] = payload;
    }
  }
  if (!r.done()) r.Fail("bytes after the last section");
  if (!have_keyframes) r.Fail("no 'keyframes' section");
  return map;
}

void WriteMap(const std::string& path, const SavedMap& map) {
  core::WriteFileAtomically(path, EncodeMap(map));
}

SavedMap ReadMap(const std::string& path) { return DecodeMap(ReadFileBytes(path), path); }

}  // namespace fieldslam::io
