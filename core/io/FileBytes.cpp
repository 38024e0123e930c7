#include "core/io/FileBytes.h"

#include "core/common/Error.h"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <memory>

namespace qs {
namespace {

struct FileCloser {
    void operator()(std::FILE* f) const noexcept { std::fclose(f); }
};
using FilePtr = std::unique_ptr<std::FILE, FileCloser>;

std::string reason() { return errno != 0 ? std::string(std::strerror(errno)) : std::string("I/O error"); }

}  // namespace

std::FILE* openFileForReading(const std::string& path) {
    std::error_code ec;
    if (std::filesystem::is_directory(path, ec))
        throw FormatError(path, "", "is a directory: expected a file (give the file's path)");
    errno = 0;
    std::FILE* f = std::fopen(path.c_str(), "rb");
    if (!f) throw FormatError(path, "", "cannot open for reading: " + reason());
    return f;
}

std::string readFileBytes(const std::string& path) {
    FilePtr f(openFileForReading(path));
    std::string bytes;
    if (std::fseek(f.get(), 0, SEEK_END) == 0) {
        const long size = std::ftell(f.get());
        if (size > 0) bytes.reserve(static_cast<std::size_t>(size));
        std::rewind(f.get());
    }
    char buf[1 << 16];
    for (;;) {
        const std::size_t n = std::fread(buf, 1, sizeof buf, f.get());
        bytes.append(buf, n);
        if (n < sizeof buf) {
            if (std::ferror(f.get())) throw FormatError(path, "", "read failed: " + reason());
            break;
        }
    }
    return bytes;
}

void writeFileBytes(const std::string& path, std::string_view bytes) {
    errno = 0;
    FilePtr f(std::fopen(path.c_str(), "wb"));
    if (!f) throw FormatError(path, "", "cannot open for writing: " + reason());
    if (!bytes.empty() && std::fwrite(bytes.data(), 1, bytes.size(), f.get()) != bytes.size())
        throw FormatError(path, "", "write failed: " + reason());
    std::FILE* raw = f.release();
    if (std::fclose(raw) != 0) throw FormatError(path, "", "write failed on close: " + reason());
}

}  // namespace qs
