#pragma once
/// \file FileBytes.h
/// Whole-file reading and writing for the format readers/writers, with FormatError messages
/// that name the file and the system's reason.

#include <cstdio>
#include <string>
#include <string_view>

namespace qs {

/// fopen(path, "rb") for a reader. Throws FormatError(path, "", reason) when it cannot be opened
/// or is a directory (which fopen opens on Linux and then reports as a huge file). The caller
/// fcloses the result.
std::FILE* openFileForReading(const std::string& path);

/// The whole content of the file at path. Throws FormatError(path, "", reason) when the file
/// cannot be opened or read.
std::string readFileBytes(const std::string& path);

/// Writes bytes to path (created or truncated). Throws FormatError when it cannot be written
/// completely (disk full, no permission, missing directory).
void writeFileBytes(const std::string& path, std::string_view bytes);

}  // namespace qs
