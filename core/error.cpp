#include "core/error.hpp"

namespace fieldslam::core {

const char* ToString(ErrorKind kind) {
  switch (kind) {
    case ErrorKind::kInvalidArgument:
      return "invalid argument";
    case ErrorKind::kConfig:
      return "config";
    case ErrorKind::kInput:
      return "input";
    case ErrorKind::kNotFound:
      return "not found";
    case ErrorKind::kIo:
      return "io";
    case ErrorKind::kNumerical:
      return "numerical";
  }
  return "unknown";
}

std::string FormatError(const ErrorLocation& loc, const std::string& message) {
  std::string out;
  if (!loc.file.empty()) {
    out += loc.file;
    if (loc.line) {
      out += ":" + std::to_string(*loc.line);
      if (loc.column) out += ":" + std::to_string(*loc.column);
    }
    if (loc.byte_offset) out += " (byte " + std::to_string(*loc.byte_offset) + ")";
    out += ": ";
  }
  if (loc.stamp_ns) out += "at t=" + std::to_string(*loc.stamp_ns) + " ns: ";
  if (!loc.key.empty()) out += "'" + loc.key + "': ";
  return out + message;
}

Error::Error(ErrorKind kind, ErrorLocation location, const std::string& message)
    : std::runtime_error(FormatError(location, message)),
      kind_(kind),
      location_(std::move(location)),
      message_(message) {}

void ThrowInput(const std::string& file, std::optional<std::int64_t> line,
                const std::string& message) {
  ErrorLocation loc;
  loc.file = file;
  loc.line = line;
  throw Error(ErrorKind::kInput, loc, message);
}

void ThrowInputAtByte(const std::string& file, std::int64_t byte_offset,
                      const std::string& message) {
  ErrorLocation loc;
  loc.file = file;
  loc.byte_offset = byte_offset;
  throw Error(ErrorKind::kInput, loc, message);
}

void ThrowNotFound(const std::string& file, const std::string& message) {
  ErrorLocation loc;
  loc.file = file;
  throw Error(ErrorKind::kNotFound, loc, message);
}

void ThrowInvalidArgument(const std::string& message) {
  throw Error(ErrorKind::kInvalidArgument, {}, message);
}

void ThrowNumerical(const std::string& message) { throw Error(ErrorKind::kNumerical, {}, message); }

}  // namespace fieldslam::core
