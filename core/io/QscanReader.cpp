#include "core/io/QscanReader.h"

#include "core/common/Error.h"
#include "core/io/Crc32.h"
#include "core/io/FileBytes.h"
#include "core/io/QscanFormat.h"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <algorithm>
#include <cstring>
#include <memory>

namespace qs {
namespace {

using namespace qscan;

/// Sequential byte source: a memory buffer or a file.
class Source {
public:
    virtual ~Source() = default;
    virtual std::uint64_t size() const = 0;
    /// Reads exactly n bytes at the current position; false at end of data.
    virtual bool read(void* dst, std::size_t n) = 0;
};

class MemorySource final : public Source {
public:
    explicit MemorySource(std::string_view b) : m_b(b) {}
    std::uint64_t size() const override { return m_b.size(); }
    bool read(void* dst, std::size_t n) override {
        if (m_b.size() - m_pos < n) return false;
        std::memcpy(dst, m_b.data() + m_pos, n);
        m_pos += n;
        return true;
    }

private:
    std::string_view m_b;
    std::size_t m_pos = 0;
};

class FileSource final : public Source {
public:
    explicit FileSource(const std::string& path) : m_path(path) {
        m_f = openFileForReading(path);
        if (std::fseek(m_f, 0, SEEK_END) != 0) fail();
        const long s = std::ftell(m_f);
        if (s < 0) fail();
        m_size = std::uint64_t(s);
        std::rewind(m_f);
    }
    ~FileSource() override { std::fclose(m_f); }
    FileSource(const FileSource&) = delete;
    FileSource& operator=(const FileSource&) = delete;
    std::uint64_t size() const override { return m_size; }
    bool read(void* dst, std::size_t n) override {
        if (n == 0) return true;
        const std::size_t got = std::fread(dst, 1, n, m_f);
        if (got != n && std::ferror(m_f)) fail();
        return got == n;
    }

private:
    [[noreturn]] void fail() { throw FormatError(m_path, "", std::string("read failed: ") + std::strerror(errno)); }
    std::string m_path;
    std::FILE* m_f = nullptr;
    std::uint64_t m_size = 0;
};

template <typename T>
T get(const char*& p) noexcept {
    T v;
    std::memcpy(&v, p, sizeof(T));
    p += sizeof(T);
    return v;
}

Eigen::Vector3d get3(const char*& p) noexcept {
    double v[3];
    std::memcpy(v, p, 24);
    p += 24;
    return Eigen::Vector3d(v[0], v[1], v[2]);
}

/// Content problem of a record whose CRCs are fine (or not): thrown as Corrupt, then reported
/// with the record's index and offset.
struct Corrupt {
    std::string what;
};

ScanPass* findPass(std::vector<ScanPass>& passes, int id) {
    for (auto& p : passes)
        if (p.passId == id) return &p;
    return nullptr;
}

void decodePass(const std::vector<char>& payload, std::vector<ScanPass>& passes) {
    if (payload.size() < kPassFixedBytes)
        throw Corrupt{"PASS record of " + std::to_string(payload.size()) + " bytes, expected >= " + std::to_string(kPassFixedBytes)};
    const char* p = payload.data();
    ScanPass pass;
    pass.passId = get<std::int32_t>(p);
    pass.sensorId = get<std::uint32_t>(p);
    pass.gridCols = get<std::int32_t>(p);
    pass.sensor.fanMinDeg = get<double>(p);
    pass.sensor.fanMaxDeg = get<double>(p);
    pass.sensor.nominalPointsPerLine = get<std::int32_t>(p);
    const std::uint32_t nameBytes = get<std::uint32_t>(p);
    if (nameBytes != payload.size() - kPassFixedBytes)
        throw Corrupt{"PASS record: sensor name of " + std::to_string(nameBytes) + " bytes does not fill the record"};
    pass.sensor.name.assign(p, nameBytes);
    if (pass.gridCols < 0 || pass.sensor.nominalPointsPerLine < 0 || !std::isfinite(pass.sensor.fanMinDeg) ||
        !std::isfinite(pass.sensor.fanMaxDeg))
        throw Corrupt{"PASS record " + std::to_string(pass.passId) + ": negative gridCols/points per line or non-finite fan range"};
    if (ScanPass* old = findPass(passes, pass.passId)) {
        const bool same = old->sensorId == pass.sensorId && old->gridCols == pass.gridCols &&
                          old->sensor.name == pass.sensor.name && old->sensor.fanMinDeg == pass.sensor.fanMinDeg &&
                          old->sensor.fanMaxDeg == pass.sensor.fanMaxDeg &&
                          old->sensor.nominalPointsPerLine == pass.sensor.nominalPointsPerLine;
        if (!same) throw Corrupt{"PASS record redeclares pass " + std::to_string(pass.passId) + " with different metadata"};
        return;
    }
    passes.push_back(std::move(pass));
}

void decodeLine(const std::vector<char>& payload, std::vector<ScanPass>& passes, bool keep) {
    if (payload.size() < kLineFixedBytes)
        throw Corrupt{"LINE record of " + std::to_string(payload.size()) + " bytes, expected >= " + std::to_string(kLineFixedBytes)};
    const char* p = payload.data();
    const std::int32_t passId = get<std::int32_t>(p);
    const std::uint32_t flags = get<std::uint32_t>(p);
    ScanPass* pass = findPass(passes, passId);
    if (!pass) throw Corrupt{"LINE record of pass " + std::to_string(passId) + ", which no PASS record declared before"};
    Scanline l;
    l.id = get<std::int64_t>(p);
    l.timestampS = get<double>(p);
    l.sensorId = get<std::uint32_t>(p);
    const std::uint32_t n = get<std::uint32_t>(p);
    l.stagePose.xMm = get<double>(p);
    l.stagePose.yMm = get<double>(p);
    l.stagePose.aDeg = get<double>(p);
    l.laserOrigin = get3(p);
    l.fanDirection = get3(p);
    l.planeNormal = get3(p);
    const bool quality = (flags & kFlagQuality) != 0;
    const std::uint64_t expect = kLineFixedBytes + std::uint64_t(n) * (quality ? 16u : 12u);
    if ((flags & ~kFlagQuality) != 0) throw Corrupt{"LINE record with unknown flags " + std::to_string(flags)};
    if (payload.size() != expect)
        throw Corrupt{"LINE record of " + std::to_string(payload.size()) + " bytes, expected " + std::to_string(expect) +
                      " for " + std::to_string(n) + " points"};
    if (pass->isOrganized() && n != std::uint32_t(pass->gridCols))
        throw Corrupt{"LINE record of organized pass " + std::to_string(passId) + " has " + std::to_string(n) +
                      " points, gridCols is " + std::to_string(pass->gridCols)};
    if (!std::isfinite(l.timestampS) || !l.laserOrigin.allFinite() || !l.fanDirection.allFinite() ||
        !l.planeNormal.allFinite() || !std::isfinite(l.stagePose.xMm) || !std::isfinite(l.stagePose.yMm) ||
        !std::isfinite(l.stagePose.aDeg))
        throw Corrupt{"LINE record " + std::to_string(l.id) + ": non-finite timestamp, stage pose or laser geometry"};
    if (!keep) return;
    l.points.resize(n);
    if (n) std::memcpy(l.points.data(), p, std::size_t(n) * 12);
    p += std::size_t(n) * 12;
    if (!pass->isOrganized())
        for (std::uint32_t k = 0; k < n; ++k)
            if (!l.points[k].allFinite())
                throw Corrupt{"LINE record " + std::to_string(l.id) + ": point " + std::to_string(k) +
                              " is not finite (only organized passes may hold NaN cells)"};
    if (quality) {
        l.quality.resize(n);
        if (n) std::memcpy(l.quality.data(), p, std::size_t(n) * 4);
    }
    pass->lines.push_back(std::move(l));
}

bool restIsZero(Source& src, std::uint64_t n) {
    char buf[4096];
    while (n > 0) {
        const std::size_t k = std::size_t(std::min<std::uint64_t>(n, sizeof buf));
        if (!src.read(buf, k)) return false;
        for (std::size_t i = 0; i < k; ++i)
            if (buf[i] != 0) return false;
        n -= k;
    }
    return true;
}

QscanReadResult parse(Source& src, const std::string& name, const QscanReadOptions& opt) {
    QscanReadResult res;
    const std::uint64_t size = src.size();
    char fixed[kHeaderFixedBytes] = {};
    if (size == 0) throw FormatError(name, "byte offset 0", "empty file: not a .qscan journal");
    const std::size_t first = size < kHeaderFixedBytes ? std::size_t(size) : kHeaderFixedBytes;
    (void)src.read(fixed, first);
    if (std::memcmp(fixed, kMagic, 8) != 0) {
        if (std::memcmp(fixed, kMagic, 5) == 0)
            throw FormatError(name, "byte offset 0", ".qscan magic damaged (file transferred in text mode?)");
        throw FormatError(name, "byte offset 0", "not a .qscan journal (magic \"QSCAN\\r\\n\\x1a\" expected)");
    }
    if (size < kHeaderFixedBytes)
        throw FormatError(name, "byte offset 0", "truncated .qscan header: file has " + std::to_string(size) + " bytes");
    const char* p = fixed + 8;
    res.version = get<std::uint32_t>(p);
    const std::uint32_t headerBytes = get<std::uint32_t>(p);
    const std::uint32_t metaBytes = get<std::uint32_t>(p);
    if (res.version == 0 || res.version > kVersion)
        throw FormatError(name, "byte offset 8", "unsupported .qscan version " + std::to_string(res.version) +
                                                     " (this build reads version " + std::to_string(kVersion) + ")");
    if (metaBytes > kMaxMetadataBytes || headerBytes != kHeaderFixedBytes + metaBytes + 4)
        throw FormatError(name, "byte offset 12", "inconsistent header size " + std::to_string(headerBytes) +
                                                      " / metadata size " + std::to_string(metaBytes));
    if (headerBytes > size)
        throw FormatError(name, "byte offset 12", "truncated .qscan header: " + std::to_string(headerBytes) +
                                                      " bytes announced, file has " + std::to_string(size));
    std::vector<char> buf(metaBytes + 4);
    if (!src.read(buf.data(), buf.size())) throw FormatError(name, "byte offset 20", "truncated .qscan header");
    std::uint32_t crc = crc32(fixed, kHeaderFixedBytes);
    crc = crc32(buf.data(), metaBytes, crc);
    std::uint32_t stored = 0;
    std::memcpy(&stored, buf.data() + metaBytes, 4);
    if (crc != stored) throw FormatError(name, "byte offset 0", "header CRC mismatch: the .qscan header is corrupt");
    res.metadata.assign(buf.data(), metaBytes);

    std::uint64_t off = headerBytes;
    std::uint64_t index = 0;
    std::vector<char> payload;
    for (;;) {
        res.validBytes = off;
        const std::uint64_t left = size - off;
        if (left == 0) break;
        auto corrupt = [&](const std::string& what) {
            const std::string loc = "record " + std::to_string(index) + " at byte offset " + std::to_string(off);
            if (!opt.recoverFromCorruption)
                throw FormatError(name, loc, what + " (readQscan with recoverFromCorruption keeps the records before it)");
            res.stoppedAtCorruption = true;
            res.corruption = name + ": " + loc + ": " + what;
            res.droppedTailBytes = left;
        };
        unsigned char prefix[kRecordPrefixBytes];
        if (left < kRecordPrefixBytes || !src.read(prefix, kRecordPrefixBytes)) {
            res.droppedTailBytes = left;  // cut inside a record prefix
            break;
        }
        std::uint32_t tag, len, pcrc;
        std::memcpy(&tag, prefix, 4);
        std::memcpy(&len, prefix + 4, 4);
        std::memcpy(&pcrc, prefix + 8, 4);
        if (crc32(prefix, 8) != pcrc) {
            bool zero = true;
            for (unsigned char c : prefix) zero = zero && c == 0;
            if (zero && restIsZero(src, left - kRecordPrefixBytes)) {
                res.droppedTailBytes = left;  // zero-filled tail after a crash
                break;
            }
            corrupt("record header CRC mismatch");
            break;
        }
        if ((tag != kTagPass && tag != kTagLine) || len > kMaxPayloadBytes) {
            corrupt("unknown record tag " + std::to_string(tag) + " or absurd length " + std::to_string(len));
            break;
        }
        if (std::uint64_t(len) + kRecordSuffixBytes > left - kRecordPrefixBytes) {
            res.droppedTailBytes = left;  // the record was cut off
            break;
        }
        payload.resize(std::size_t(len) + kRecordSuffixBytes);
        if (!src.read(payload.data(), payload.size())) {
            res.droppedTailBytes = left;
            break;
        }
        std::uint32_t stored2;
        std::memcpy(&stored2, payload.data() + len, 4);
        payload.resize(len);
        if (crc32(payload.data(), len) != stored2) {
            corrupt(std::string(tag == kTagPass ? "PASS" : "LINE") + " record payload CRC mismatch");
            break;
        }
        try {
            if (tag == kTagPass) decodePass(payload, res.passes);
            else decodeLine(payload, res.passes, opt.keepLines);
        } catch (const Corrupt& c) {
            corrupt(c.what);
            break;
        }
        ++res.recordCount;
        ++index;
        off += kRecordPrefixBytes + len + kRecordSuffixBytes;
    }
    return res;
}

}  // namespace

QscanReadResult readQscan(const std::string& path, const QscanReadOptions& options) {
    FileSource src(path);
    return parse(src, path, options);
}

QscanReadResult parseQscan(std::string_view bytes, const std::string& name, const QscanReadOptions& options) {
    MemorySource src(bytes);
    return parse(src, name, options);
}

}  // namespace qs
