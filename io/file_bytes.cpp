#include "io/file_bytes.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "core/error.hpp"

namespace fieldslam::io {
namespace {

[[noreturn]] void ThrowIo(const std::string& path, const std::string& message) {
  core::ErrorLocation location;
  location.file = path;
  throw core::Error(core::ErrorKind::kIo, location, message);
}

// One read(2) loop into `buffer` (std::string or std::vector<char>), sized by fstat.
template <class Buffer>
void ReadInto(const std::string& path, Buffer& buffer) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) {
    if (errno == ENOENT) core::ThrowNotFound(path, "file does not exist");
    ThrowIo(path, std::string("cannot open for reading: ") + std::strerror(errno));
  }
  struct stat info {};
  if (::fstat(fd, &info) != 0 || !S_ISREG(info.st_mode)) {
    const bool folder = S_ISDIR(info.st_mode);
    ::close(fd);
    ThrowIo(path, folder ? "is a folder, expected a file" : "is not a regular file");
  }
  buffer.resize(static_cast<std::size_t>(info.st_size));
  std::size_t done = 0;
  while (done < buffer.size()) {
    const ssize_t got = ::read(fd, buffer.data() + done, buffer.size() - done);
    if (got < 0 && errno == EINTR) continue;
    if (got == 0) {  // the file shrank while being read
      buffer.resize(done);
      break;
    }
    if (got < 0) {
      const int error = errno;
      ::close(fd);
      ThrowIo(path, std::string("read failed: ") + std::strerror(error));
    }
    done += static_cast<std::size_t>(got);
  }
  ::close(fd);
}

}  // namespace

std::string ReadFileBytes(const std::string& path) {
  std::string bytes;
  ReadInto(path, bytes);
  return bytes;
}

void ReadFileInto(const std::string& path, std::vector<char>& buffer) { ReadInto(path, buffer); }

}  // namespace fieldslam::io
