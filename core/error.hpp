#pragma once
/// The typed error of fieldslam: what went wrong, and where in the input it was found.

#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>

namespace fieldslam::core {

/// What kind of failure an Error reports; apps map kinds to exit codes.
enum class ErrorKind {
  kInvalidArgument,  ///< A caller passed a value outside the contract (a programming error).
  kConfig,           ///< A configuration file or override is wrong.
  kInput,            ///< A data file or sensor stream is malformed, truncated or inconsistent.
  kNotFound,         ///< A file or folder that must exist does not.
  kIo,               ///< Reading or writing failed at the operating-system level.
  kNumerical,        ///< A computation has no meaningful result (degenerate, not finite).
};

/// Short lower-case name of a kind ("config", "input", ...).
const char* ToString(ErrorKind kind);

/// Where in the input an error was found. Every field is optional.
struct ErrorLocation {
  std::string file;                         ///< Path of the file, or a source name ("--set").
  std::optional<std::int64_t> line;         ///< 1-based line number.
  std::optional<std::int64_t> column;       ///< 1-based column.
  std::optional<std::int64_t> byte_offset;  ///< Offset from the start of the file, bytes.
  std::optional<std::int64_t> stamp_ns;     ///< Time stamp of the offending measurement.
  std::string key;                          ///< Config key path or column name.
};

/// An exception carrying a kind, a location and a message: "file:line: key: message".
class Error : public std::runtime_error {
 public:
  Error(ErrorKind kind, ErrorLocation location, const std::string& message);

  /// The kind of failure.
  ErrorKind kind() const { return kind_; }
  /// Where it was found.
  const ErrorLocation& location() const { return location_; }
  /// The message without the location prefix.
  const std::string& message() const { return message_; }

 private:
  ErrorKind kind_;
  ErrorLocation location_;
  std::string message_;
};

/// Formats "file:line:column: [key] message" (parts that are absent are left out).
std::string FormatError(const ErrorLocation& location, const std::string& message);

/// Shorthands that build and throw an Error of one kind.
[[noreturn]] void ThrowInput(const std::string& file, std::optional<std::int64_t> line,
                             const std::string& message);
[[noreturn]] void ThrowInputAtByte(const std::string& file, std::int64_t byte_offset,
                                   const std::string& message);
[[noreturn]] void ThrowNotFound(const std::string& file, const std::string& message);
[[noreturn]] void ThrowInvalidArgument(const std::string& message);
[[noreturn]] void ThrowNumerical(const std::string& message);

}  // namespace fieldslam::core
