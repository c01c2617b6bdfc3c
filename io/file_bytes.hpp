#pragma once
/// Whole-file reads for the binary readers (writes go through core/atomic_file.hpp).

#include <string>
#include <vector>

namespace fieldslam::io {

/// The bytes of a file. Throws core::Error kNotFound when it does not exist, kIo when it cannot
/// be read.
std::string ReadFileBytes(const std::string& path);

/// The same into a caller's buffer (resized, capacity kept): a scan stream reads a 1-2 MB file
/// ten times a second, and a fresh buffer each time costs more in page faults than the read.
void ReadFileInto(const std::string& path, std::vector<char>& buffer);

}  // namespace fieldslam::io
