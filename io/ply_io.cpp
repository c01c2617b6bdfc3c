#include "io/ply_io.hpp"

#include <algorithm>
#include <cstdio>
#include <cstring>

#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "core/strings.hpp"
#include "io/cloud_builder.hpp"
#include "io/file_bytes.hpp"

namespace fieldslam::io {
namespace {

struct PlyProperty {
  std::string name;
  ScalarType type = ScalarType::kFloat32;
  bool is_list = false;
  ScalarType count_type = ScalarType::kUInt8;  // lists only
  FieldRole role = FieldRole::kOther;
};

struct PlyElement {
  std::string name;
  std::size_t count = 0;
  std::vector<PlyProperty> properties;
  std::int64_t line = 0;
};

struct PlyHeader {
  std::string format;
  std::vector<PlyElement> elements;
  std::size_t body_offset = 0;
  std::int64_t body_line = 0;  // line number of end_header
};

std::optional<ScalarType> PlyType(std::string_view t) {
  if (t == "char" || t == "int8") return ScalarType::kInt8;
  if (t == "uchar" || t == "uint8") return ScalarType::kUInt8;
  if (t == "short" || t == "int16") return ScalarType::kInt16;
  if (t == "ushort" || t == "uint16") return ScalarType::kUInt16;
  if (t == "int" || t == "int32") return ScalarType::kInt32;
  if (t == "uint" || t == "uint32") return ScalarType::kUInt32;
  if (t == "float" || t == "float32") return ScalarType::kFloat32;
  if (t == "double" || t == "float64") return ScalarType::kFloat64;
  return std::nullopt;
}

ScalarType RequireType(std::string_view t, const std::string& name, std::int64_t line) {
  const auto type = PlyType(t);
  if (!type) {
    core::ThrowInput(name, line, "unknown PLY property type '" + std::string(t) + "'");
  }
  return *type;
}

PlyHeader ParseHeader(const std::string& bytes, const std::string& name) {
  PlyHeader h;
  std::size_t pos = 0;
  std::int64_t line_number = 0;
  bool ended = false;
  while (pos < bytes.size()) {
    std::size_t end = bytes.find('\n', pos);
    if (end == std::string::npos) end = bytes.size();
    const std::string_view line = core::Trim(std::string_view(bytes).substr(pos, end - pos));
    pos = std::min(bytes.size(), end + 1);
    ++line_number;
    if (line_number == 1) {
      if (line != "ply") core::ThrowInput(name, 1, "not a PLY file (first line is not 'ply')");
      continue;
    }
    if (line.empty()) continue;
    const auto tokens = core::Split(line, " \t");
    const std::string_view key = tokens.front();
    if (key == "comment" || key == "obj_info") continue;
    if (key == "end_header") {
      ended = true;
      h.body_offset = pos;
      h.body_line = line_number;
      break;
    }
    if (key == "format") {
      if (tokens.size() != 3 || (tokens[1] != "ascii" && tokens[1] != "binary_little_endian" &&
                                 tokens[1] != "binary_big_endian")) {
        core::ThrowInput(name, line_number, "bad PLY format line '" + std::string(line) + "'");
      }
      h.format = std::string(tokens[1]);
    } else if (key == "element") {
      const auto count = tokens.size() == 3 ? core::ParseInt(tokens[2]) : std::nullopt;
      if (!count || *count < 0) {
        core::ThrowInput(name, line_number, "bad PLY element line '" + std::string(line) + "'");
      }
      PlyElement e;
      e.name = std::string(tokens[1]);
      e.count = static_cast<std::size_t>(*count);
      e.line = line_number;
      h.elements.push_back(e);
    } else if (key == "property") {
      if (h.elements.empty()) {
        core::ThrowInput(name, line_number, "PLY property before any element");
      }
      PlyProperty p;
      if (tokens.size() == 5 && tokens[1] == "list") {
        p.is_list = true;
        p.count_type = RequireType(tokens[2], name, line_number);
        if (IsFloating(p.count_type)) {
          core::ThrowInput(name, line_number, "PLY list count type must be an integer");
        }
        p.type = RequireType(tokens[3], name, line_number);
        p.name = std::string(tokens[4]);
      } else if (tokens.size() == 3) {
        p.type = RequireType(tokens[1], name, line_number);
        p.name = std::string(tokens[2]);
        p.role = RoleOfField(p.name);
      } else {
        core::ThrowInput(name, line_number, "bad PLY property line '" + std::string(line) + "'");
      }
      h.elements.back().properties.push_back(p);
    } else {
      core::ThrowInput(name, line_number, "unknown PLY header keyword '" + std::string(key) + "'");
    }
  }
  if (!ended) core::ThrowInput(name, line_number, "PLY header has no end_header line");
  if (h.format.empty()) core::ThrowInput(name, h.body_line, "PLY header has no format line");
  return h;
}

// Splits the ascii body into lines of tokens on demand, tracking line numbers.
class AsciiBody {
 public:
  AsciiBody(const std::string& bytes, std::size_t pos, std::int64_t line)
      : bytes_(bytes), pos_(pos), line_(line) {}
  // The tokens of the next non-empty line; false at the end of the file.
  bool NextLine(std::vector<std::string_view>& tokens) {
    while (pos_ < bytes_.size()) {
      std::size_t end = bytes_.find('\n', pos_);
      if (end == std::string::npos) end = bytes_.size();
      const std::string_view line = core::Trim(std::string_view(bytes_).substr(pos_, end - pos_));
      pos_ = end + 1;
      ++line_;
      if (line.empty()) continue;
      tokens = core::Split(line, " \t");
      return true;
    }
    return false;
  }
  std::int64_t line() const { return line_; }

 private:
  const std::string& bytes_;
  std::size_t pos_;
  std::int64_t line_;
};

struct VertexRoles {
  std::optional<std::size_t> index[6];  // x y z intensity ring time: property index
};

VertexRoles RolesOf(const PlyElement& e) {
  VertexRoles r;
  for (std::size_t k = 0; k < e.properties.size(); ++k) {
    const auto role = e.properties[k].role;
    if (role != FieldRole::kOther && !e.properties[k].is_list) {
      auto& slot = r.index[static_cast<int>(role)];
      if (!slot) slot = k;
    }
  }
  return r;
}

void AddVertex(CloudBuilder& builder, const VertexRoles& roles,
               const std::vector<ScalarValue>& values) {
  auto get = [&](FieldRole role) -> ScalarValue {
    const auto& slot = roles.index[static_cast<int>(role)];
    return slot ? values[*slot] : ScalarValue{};
  };
  builder.Add(get(FieldRole::kX).real, get(FieldRole::kY).real, get(FieldRole::kZ).real,
              get(FieldRole::kIntensity).real, get(FieldRole::kRing), get(FieldRole::kTime));
}

// Returns the line of the first non-empty line after the declared elements (0: none).
std::int64_t ReadAscii(const PlyHeader& h, const std::string& bytes, const std::string& name,
                       const PlyElement* vertex, const VertexRoles& roles, CloudBuilder& builder) {
  AsciiBody body(bytes, h.body_offset, h.body_line);
  std::vector<std::string_view> tokens;
  std::vector<ScalarValue> values;
  for (const auto& e : h.elements) {
    values.assign(e.properties.size(), ScalarValue{});
    for (std::size_t item = 0; item < e.count; ++item) {
      if (!body.NextLine(tokens)) {
        core::ThrowInput(name, body.line(),
                         "file ends in element '" + e.name + "' after " + std::to_string(item) +
                             " of the " + std::to_string(e.count) + " items the header (line " +
                             std::to_string(e.line) + ") promises");
      }
      std::size_t t = 0;
      for (std::size_t k = 0; k < e.properties.size(); ++k) {
        const PlyProperty& p = e.properties[k];
        auto take = [&](ScalarType type) -> ScalarValue {
          if (t >= tokens.size()) {
            core::ThrowInput(
                name, body.line(),
                "element '" + e.name + "' item has too few values (property '" + p.name + "')");
          }
          const auto v = ParseScalar(tokens[t], type);
          if (!v) {
            core::ThrowInput(
                name, body.line(),
                "property '" + p.name + "': not a number: '" + std::string(tokens[t]) + "'");
          }
          ++t;
          return *v;
        };
        if (p.is_list) {
          const ScalarValue n = take(p.count_type);
          if (n.integer < 0) core::ThrowInput(name, body.line(), "negative list length");
          for (std::int64_t j = 0; j < n.integer; ++j) take(p.type);
        } else {
          values[k] = take(p.type);
        }
      }
      if (&e == vertex) AddVertex(builder, roles, values);
    }
  }
  return body.NextLine(tokens) ? body.line() : 0;
}

// Returns the bytes after the declared elements.
std::size_t ReadBinary(const PlyHeader& h, const std::string& bytes, const std::string& name,
                       const PlyElement* vertex, const VertexRoles& roles, CloudBuilder& builder) {
  const bool big = h.format == "binary_big_endian";
  const auto* data = reinterpret_cast<const unsigned char*>(bytes.data());
  std::size_t pos = h.body_offset;
  std::vector<ScalarValue> values;
  for (const auto& e : h.elements) {
    values.assign(e.properties.size(), ScalarValue{});
    bool fixed = true;
    std::size_t item_size = 0;
    for (const auto& p : e.properties) {
      fixed = fixed && !p.is_list;
      item_size += SizeOf(p.type);
    }
    if (fixed && item_size > 0 && e.count > (bytes.size() - pos) / item_size) {
      core::ThrowInputAtByte(
          name, static_cast<std::int64_t>(bytes.size()),
          "element '" + e.name + "' (header line " + std::to_string(e.line) +
              "): " + std::to_string(e.count) + " items of " + std::to_string(item_size) +
              " bytes need " + std::to_string(e.count * item_size) + " bytes, " +
              std::to_string(bytes.size() - pos) + " remain after byte " + std::to_string(pos));
    }
    for (std::size_t item = 0; item < e.count; ++item) {
      for (std::size_t k = 0; k < e.properties.size(); ++k) {
        const PlyProperty& p = e.properties[k];
        auto take = [&](ScalarType type) -> ScalarValue {
          const std::size_t size = SizeOf(type);
          if (bytes.size() - pos < size) {
            core::ThrowInputAtByte(name, static_cast<std::int64_t>(pos),
                                   "file ends in element '" + e.name + "' item " +
                                       std::to_string(item) + " of " + std::to_string(e.count));
          }
          const ScalarValue v = DecodeScalar(data + pos, type, big);
          pos += size;
          return v;
        };
        if (p.is_list) {
          const std::size_t at = pos;
          const ScalarValue n = take(p.count_type);
          const std::size_t size = SizeOf(p.type);
          if (n.integer < 0 || static_cast<std::size_t>(n.integer) > (bytes.size() - pos) / size) {
            core::ThrowInputAtByte(name, static_cast<std::int64_t>(at),
                                   "list of " + std::to_string(n.integer) + " values in element '" +
                                       e.name + "' runs past the end of the file");
          }
          pos += static_cast<std::size_t>(n.integer) * size;
        } else {
          values[k] = take(p.type);
        }
      }
      if (&e == vertex) AddVertex(builder, roles, values);
    }
  }
  return bytes.size() - pos;
}

}  // namespace

PointCloudReadResult ParsePly(const std::string& bytes, const std::string& name,
                              const PointCloudReadOptions& options) {
  const PlyHeader h = ParseHeader(bytes, name);
  const PlyElement* vertex = nullptr;
  for (const auto& e : h.elements) {
    if (e.name == "vertex") vertex = &e;
  }
  if (vertex == nullptr) core::ThrowInput(name, h.body_line, "PLY has no 'vertex' element");
  const VertexRoles roles = RolesOf(*vertex);
  for (const FieldRole axis : {FieldRole::kX, FieldRole::kY, FieldRole::kZ}) {
    if (!roles.index[static_cast<int>(axis)]) {
      core::ThrowInput(name, vertex->line, "PLY vertex element has no scalar x, y and z");
    }
  }
  const auto& time_slot = roles.index[static_cast<int>(FieldRole::kTime)];
  CloudBuilder builder(
      name, roles.index[static_cast<int>(FieldRole::kRing)].has_value(),
      time_slot ? std::optional<ScalarType>(vertex->properties[*time_slot].type) : std::nullopt,
      options.time_unit, std::min(vertex->count, bytes.size() / 4 + 1));
  // Data past what the header declares is a truncated header count or a concatenation: the
  // declared items are read, the rest is said, not read.
  if (h.format == "ascii") {
    const std::int64_t extra = ReadAscii(h, bytes, name, vertex, roles, builder);
    if (extra > 0 && options.logger) {
      options.logger->Warn(name + ":" + std::to_string(extra) +
                           ": data after the last item the header declares; ignored");
    }
  } else {
    const std::size_t extra = ReadBinary(h, bytes, name, vertex, roles, builder);
    if (extra > 0 && options.logger) {
      options.logger->Warn(name + ": " + std::to_string(extra) +
                           " bytes after the last item the header declares; ignored");
    }
  }
  PointCloudReadResult result = builder.Finish(options.logger);
  for (const auto& p : vertex->properties) result.fields.push_back(p.name);
  result.encoding = h.format;
  return result;
}

PointCloudReadResult ReadPly(const std::string& path, const PointCloudReadOptions& options) {
  return ParsePly(ReadFileBytes(path), path, options);
}

namespace {

template <class T>
void Append(std::string& out, T value, bool big) {
  unsigned char buffer[sizeof(T)];
  std::memcpy(buffer, &value, sizeof(T));
  if (big) std::reverse(buffer, buffer + sizeof(T));
  out.append(reinterpret_cast<const char*>(buffer), sizeof(T));
}

}  // namespace

std::string EncodePly(const core::LidarScan& scan, PlyEncoding encoding) {
  const char* format = encoding == PlyEncoding::kAscii                ? "ascii"
                       : encoding == PlyEncoding::kBinaryLittleEndian ? "binary_little_endian"
                                                                      : "binary_big_endian";
  std::string out = std::string("ply\nformat ") + format +
                    " 1.0\ncomment written by fieldslam\nelement vertex " +
                    std::to_string(scan.points.size()) +
                    "\nproperty float x\nproperty float y\nproperty float z\n"
                    "property float intensity\n";
  if (scan.has_ring) out += "property ushort ring\n";
  if (scan.has_point_time) out += "property double t\n";
  out += "end_header\n";
  const bool big = encoding == PlyEncoding::kBinaryBigEndian;
  char buffer[160];
  for (const auto& p : scan.points) {
    const double t = core::ToSeconds(scan.stamp_ns + p.time_offset_ns);
    if (encoding == PlyEncoding::kAscii) {
      int len =
          std::snprintf(buffer, sizeof(buffer), "%.9g %.9g %.9g %.9g",
                        static_cast<double>(p.position.x()), static_cast<double>(p.position.y()),
                        static_cast<double>(p.position.z()), static_cast<double>(p.intensity));
      out.append(buffer, static_cast<std::size_t>(len));
      if (scan.has_ring) out += " " + std::to_string(p.ring);
      if (scan.has_point_time) {
        len = std::snprintf(buffer, sizeof(buffer), " %.17g", t);
        out.append(buffer, static_cast<std::size_t>(len));
      }
      out += '\n';
    } else {
      Append(out, p.position.x(), big);
      Append(out, p.position.y(), big);
      Append(out, p.position.z(), big);
      Append(out, p.intensity, big);
      if (scan.has_ring) Append(out, p.ring, big);
      if (scan.has_point_time) Append(out, t, big);
    }
  }
  return out;
}

void WritePly(const std::string& path, const core::LidarScan& scan, PlyEncoding encoding) {
  core::WriteFileAtomically(path, EncodePly(scan, encoding));
}

}  // namespace fieldslam::io
