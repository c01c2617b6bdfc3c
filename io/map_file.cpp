#include "io/map_file.hpp"

#include <zlib.h>

#include <algorithm>
#include <tuple>

#include "core/atomic_file.hpp"
#include "core/byte_codec.hpp"
#include "core/error.hpp"
#include "io/file_bytes.hpp"

namespace fieldslam::io {

namespace {

constexpr char kMagic[8] = {'F', 'S', 'L', 'M', 'A', 'P', '\0', '\0'};
constexpr std::size_t kKeyframeBytes = 2 * 8 + (3 + 4 + 36) * 8;
constexpr std::size_t kGeoreferenceBytes = (3 + 7) * 8;

std::uint32_t Crc(const std::string& payload) {
  return static_cast<std::uint32_t>(
      crc32_z(0L, reinterpret_cast<const Bytef*>(payload.data()), payload.size()));
}

using Reader = core::ByteReader;

std::string KeyframesPayload(const std::vector<MapKeyframe>& keyframes) {
  core::ByteWriter p;
  p.Put(static_cast<std::uint64_t>(keyframes.size()));
  for (const MapKeyframe& k : keyframes) {
    p.Put(k.id);
    p.Put(k.stamp_ns);
    p.PutPose(k.T_world_body);
    for (int r = 0; r < 6; ++r)
      for (int c = 0; c < 6; ++c) p.Put(k.covariance(r, c));
  }
  return p.Take();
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

std::string LayersPayload(std::vector<MapLayerFile> layers) {
  std::sort(layers.begin(), layers.end(), [](const MapLayerFile& a, const MapLayerFile& b) {
    return std::tie(a.mapper, a.name) < std::tie(b.mapper, b.name);
  });
  core::ByteWriter p;
  p.Put(static_cast<std::uint32_t>(layers.size()));
  for (const MapLayerFile& f : layers) {
    p.Put(static_cast<std::uint32_t>(f.mapper.size()));
    p.Append(f.mapper);
    p.Put(static_cast<std::uint32_t>(f.name.size()));
    p.Append(f.name);
    p.Put(static_cast<std::uint64_t>(f.bytes.size()));
    p.Append(f.bytes);
  }
  return p.Take();
}

std::vector<MapLayerFile> DecodeLayers(const std::string& payload, const std::string& file) {
  Reader r(payload, file + " section 'mapper_layers'");
  const auto n = r.Get<std::uint32_t>("the file count");
  // Each file takes at least 16 bytes: an untrusted count cannot reserve more than that.
  if (n > r.left() / 16)
    r.Fail("declares " + std::to_string(n) + " files in " + std::to_string(r.left()) + " bytes");
  std::vector<MapLayerFile> out(n);
  for (MapLayerFile& f : out) {
    f.mapper = r.Take(r.Get<std::uint32_t>("a mapper's name"), "a mapper's name");
    f.name = r.Take(r.Get<std::uint32_t>("a file's name"), "a file's name");
    f.bytes = r.Take(r.Get<std::uint64_t>("a file's bytes"), "a file's bytes");
    // A name is written into a folder by whoever extracts the layers: never a path.
    if (f.mapper.empty() || f.name.empty() || f.name == "." || f.name == ".." ||
        f.name.find_first_of(std::string("/\\\0", 3)) != std::string::npos)
      r.Fail("a layer file of mapper '" + f.mapper + "' is named '" + f.name +
             "': not a plain file name");
  }
  if (!r.done()) r.Fail("bytes after the last file");
  return out;
}

}  // namespace

std::string EncodeMap(const SavedMap& map) {
  std::map<std::string, std::string> sections = map.other_sections;
  sections["keyframes"] = KeyframesPayload(map.keyframes);
  if (map.georeference) {
    core::ByteWriter p;
    p.Put(map.georeference->origin.latitude_deg);
    p.Put(map.georeference->origin.longitude_deg);
    p.Put(map.georeference->origin.altitude_m);
    p.PutPose(map.georeference->T_geo_world);
    sections["georeference"] = p.Take();
  }
  if (!map.layers.empty()) sections["mapper_layers"] = LayersPayload(map.layers);
  core::ByteWriter out;
  out.Append(std::string(kMagic, sizeof(kMagic)));
  out.Put(kMapFormatVersion);
  out.Put(static_cast<std::uint32_t>(sections.size()));
  for (const auto& [name, payload] : sections) {  // by name: the same map, the same bytes
    out.Put(static_cast<std::uint32_t>(name.size()));
    out.Append(name);
    out.Put(static_cast<std::uint64_t>(payload.size()));
    out.Put(Crc(payload));
    out.Append(payload);
  }
  return out.Take();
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
    } else if (section == "mapper_layers") {
      map.layers = DecodeLayers(payload, name);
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

core::LocalizationMap ToLocalizationMap(const SavedMap& map, const std::string& name) {
  core::LocalizationMap out;
  out.name = name;
  for (const MapKeyframe& k : map.keyframes) out.keyframes.push_back({k.stamp_ns, k.T_world_body});
  if (map.georeference) {
    out.geo_origin = map.georeference->origin;
    out.T_geo_world = map.georeference->T_geo_world;
  }
  out.sections = map.other_sections;
  return out;
}

}  // namespace fieldslam::io
