#pragma once
/// fieldslam map files (`.fsmap`): what a run leaves for a later one to localize against,
/// written by api::System::SaveMap. A versioned binary format of named sections:
///
///   header   "FSLMAP\0\0" (8 bytes), u32 format version, u32 section count
///   section  u32 name length, name (UTF-8), u64 payload size, u32 CRC-32 of the payload
///            (zlib's), payload
///
/// all little-endian. Sections this version knows: "keyframes" (u64 count; per keyframe i64
/// id, i64 stamp ns, 3 doubles t, 4 doubles q (x y z w) of T_world_body, 36 doubles of its
/// marginal covariance [dt, dphi], row-major) and "georeference" (3 doubles latitude deg,
/// longitude deg, altitude m of the ENU origin, then 7 doubles t q of T_geo_world) and
/// "mapper_layers" (the mappers' layer files as the mapping run wrote them: u32 count; per file
/// u32 + the mapper's name, u32 + the file's name, u64 + its bytes). The other sections are the
/// frontends' (Frontend::MapSections, e.g. "lidar_keyframe_scans"), kept here
/// as opaque bytes, so a map read and written again is the same file.
///
/// Reading refuses, with a core::Error kInput naming the file and the section: a file that is
/// not a map, a version newer than kMapFormatVersion, a truncated section, a checksum mismatch,
/// a known section whose payload does not have its size, a layer file name that is empty or
/// holds a folder.

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "core/geodesy.hpp"
#include "core/map_data.hpp"
#include "core/se3.hpp"
#include "core/time.hpp"

namespace fieldslam::io {

/// The format version this build writes and the newest it reads.
inline constexpr std::uint32_t kMapFormatVersion = 1;

/// One keyframe of a map.
struct MapKeyframe {
  std::int64_t id = 0;
  core::Timestamp stamp_ns = 0;
  core::SE3 T_world_body;
  core::Matrix6d covariance = core::Matrix6d::Zero();  ///< [dt (m), dphi (rad)].
};

/// Where the map's world frame sits on the Earth.
struct MapGeoreference {
  core::Geodetic origin;  ///< WGS84 origin of the ENU geo-frame.
  core::SE3 T_geo_world;  ///< The world frame in that ENU frame.
};

/// One file of a mapper's layers, byte for byte.
struct MapLayerFile {
  std::string mapper;  ///< The mapper that wrote it ("water").
  std::string name;    ///< Its file name ("water_path.geojson"), no folder.
  std::string bytes;   ///< Its content.
};

/// A map in memory.
struct SavedMap {
  std::vector<MapKeyframe> keyframes;
  std::optional<MapGeoreference> georeference;
  /// The mappers' layers at the end of the mapping run (by mapper, then file name).
  std::vector<MapLayerFile> layers;
  /// Sections this version does not interpret, by name, byte for byte.
  std::map<std::string, std::string> other_sections;
};

/// The file's bytes.
std::string EncodeMap(const SavedMap& map);
/// Decodes bytes read from `name` (named in errors); throws core::Error kInput.
SavedMap DecodeMap(const std::string& bytes, const std::string& name);
/// Writes a map atomically (a temporary file renamed on completion); throws kIo.
void WriteMap(const std::string& path, const SavedMap& map);
/// Reads a map; throws kNotFound / kIo for the file, kInput for its content.
SavedMap ReadMap(const std::string& path);
/// The map as the estimator localizes against it (estimator.mode: localize): the keyframes'
/// stamps and poses, the georeference and the frontends' sections; `name` is where it came from.
core::LocalizationMap ToLocalizationMap(const SavedMap& map, const std::string& name);

}  // namespace fieldslam::io
