#include "core/io/QscanWriter.h"

#include "core/common/Error.h"
#include "core/io/Crc32.h"
#include "core/io/QscanFormat.h"
#include "core/io/QscanReader.h"

#include <cerrno>
#include <cmath>
#include <algorithm>
#include <cstring>
#include <utility>

// POSIX file descriptors: one write() per record and fsync() are not expressible with <cstdio>.
#include <fcntl.h>
#include <sys/uio.h>
#include <unistd.h>

namespace qs {
namespace {

using namespace qscan;

template <typename T>
void put(std::string& b, T v) {
    char c[sizeof(T)];
    std::memcpy(c, &v, sizeof(T));
    b.append(c, sizeof(T));
}

void put3(std::string& b, const Eigen::Vector3d& v) {
    const double d[3] = {v.x(), v.y(), v.z()};
    b.append(reinterpret_cast<const char*>(d), 24);
}

bool sameMeta(const ScanPass& a, std::uint32_t sensorId, int gridCols, const SensorModel& s) {
    return a.sensorId == sensorId && a.gridCols == gridCols && a.sensor.name == s.name &&
           a.sensor.fanMinDeg == s.fanMinDeg && a.sensor.fanMaxDeg == s.fanMaxDeg &&
           a.sensor.nominalPointsPerLine == s.nominalPointsPerLine;
}

}  // namespace

QscanWriter::QscanWriter(const std::string& path, Mode mode, const QscanWriteOptions& options)
    : m_path(path), m_options(options) {
    if (options.fsyncEveryRecords < 0)
        throw InvalidArgument("QscanWriter: fsyncEveryRecords must be >= 0, got " + std::to_string(options.fsyncEveryRecords));
    if (options.metadata.size() > kMaxMetadataBytes)
        throw InvalidArgument("QscanWriter: metadata of " + std::to_string(options.metadata.size()) +
                              " bytes exceeds the 1 MiB limit");
    if (mode == Mode::Create) {
        m_fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
        if (m_fd < 0) failIo("cannot create");
        std::string h(kMagic, 8);
        put(h, kVersion);
        put(h, std::uint32_t(kHeaderFixedBytes + options.metadata.size() + 4));
        put(h, std::uint32_t(options.metadata.size()));
        h += options.metadata;
        put(h, crc32(h.data(), h.size()));
        writeAll(h.data(), h.size());
        m_fileBytes = h.size();
        return;
    }
    QscanReadOptions ro;
    ro.keepLines = false;
    const QscanReadResult existing = readQscan(path, ro);  // throws on a corrupt journal
    if (existing.droppedTailBytes > 0 && !options.truncateTornTail)
        throw FormatError(path, "byte offset " + std::to_string(existing.validBytes),
                          "journal ends with a torn record of " + std::to_string(existing.droppedTailBytes) +
                              " bytes; set truncateTornTail to cut it before appending");
    m_fd = ::open(path.c_str(), O_WRONLY | O_CLOEXEC);
    if (m_fd < 0) failIo("cannot open for appending");
    if (existing.droppedTailBytes > 0 && ::ftruncate(m_fd, off_t(existing.validBytes)) != 0)
        failIo("cannot cut the torn tail");
    if (::lseek(m_fd, off_t(existing.validBytes), SEEK_SET) < 0) failIo("cannot seek");
    m_fileBytes = existing.validBytes;
    m_records = existing.recordCount;
    for (const auto& p : existing.passes) m_passes.push_back({p.passId, p.sensorId, p.gridCols, p.sensor});
}

QscanWriter::~QscanWriter() {
    try {
        close();
    } catch (...) {  // a destructor must not throw; close() reports errors to callers who care
    }
}

QscanWriter::QscanWriter(QscanWriter&& o) noexcept
    : m_path(std::move(o.m_path)), m_options(std::move(o.m_options)), m_fd(std::exchange(o.m_fd, -1)),
      m_fileBytes(o.m_fileBytes), m_records(o.m_records), m_sinceSync(o.m_sinceSync),
      m_passes(std::move(o.m_passes)), m_record(std::move(o.m_record)) {}

QscanWriter& QscanWriter::operator=(QscanWriter&& o) noexcept {
    if (this != &o) {
        try {
            close();
        } catch (...) {
        }
        m_path = std::move(o.m_path);
        m_options = std::move(o.m_options);
        m_fd = std::exchange(o.m_fd, -1);
        m_fileBytes = o.m_fileBytes;
        m_records = o.m_records;
        m_sinceSync = o.m_sinceSync;
        m_passes = std::move(o.m_passes);
        m_record = std::move(o.m_record);
    }
    return *this;
}

void QscanWriter::failIo(const std::string& what) const {
    throw FormatError(m_path, "", what + ": " + std::strerror(errno));
}

void QscanWriter::writeAll(const char* data, std::size_t n) {
    while (n > 0) {
        const ssize_t w = ::write(m_fd, data, n);
        if (w < 0) {
            if (errno == EINTR) continue;
            failIo("write failed");
        }
        data += w;
        n -= std::size_t(w);
    }
}

void QscanWriter::writeRecord(std::uint32_t tag) {
    // m_record holds 12 placeholder prefix bytes followed by the payload.
    const std::size_t len = m_record.size() - kRecordPrefixBytes;
    char* b = m_record.data();
    const auto len32 = std::uint32_t(len);
    std::memcpy(b, &tag, 4);
    std::memcpy(b + 4, &len32, 4);
    const std::uint32_t pcrc = crc32(b, 8);
    std::memcpy(b + 8, &pcrc, 4);
    put(m_record, crc32(m_record.data() + kRecordPrefixBytes, len));
    writeAll(m_record.data(), m_record.size());
    m_fileBytes += m_record.size();
    ++m_records;
    if (m_options.fsyncEveryRecords > 0 && ++m_sinceSync >= std::uint64_t(m_options.fsyncEveryRecords)) sync();
}

void QscanWriter::declarePass(const ScanPass& pass) {
    if (!isOpen()) throw InvalidArgument("QscanWriter::declarePass: " + m_path + " is closed");
    for (const auto& d : m_passes)
        if (d.passId == pass.passId) {
            if (!sameMeta(pass, d.sensorId, d.gridCols, d.sensor))
                throw InvalidArgument("QscanWriter::declarePass: pass " + std::to_string(pass.passId) +
                                      " is already declared in " + m_path + " with different metadata");
            return;
        }
    if (pass.gridCols < 0 || pass.sensor.nominalPointsPerLine < 0 || !std::isfinite(pass.sensor.fanMinDeg) ||
        !std::isfinite(pass.sensor.fanMaxDeg) || pass.sensor.name.size() > (1u << 16))
        throw InvalidArgument("QscanWriter::declarePass: pass " + std::to_string(pass.passId) +
                              ": negative gridCols/points per line, non-finite fan range or sensor name > 64 KiB");
    m_record.assign(kRecordPrefixBytes, '\0');
    put(m_record, std::int32_t(pass.passId));
    put(m_record, pass.sensorId);
    put(m_record, std::int32_t(pass.gridCols));
    put(m_record, pass.sensor.fanMinDeg);
    put(m_record, pass.sensor.fanMaxDeg);
    put(m_record, std::int32_t(pass.sensor.nominalPointsPerLine));
    put(m_record, std::uint32_t(pass.sensor.name.size()));
    m_record += pass.sensor.name;
    writeRecord(kTagPass);
    m_passes.push_back({pass.passId, pass.sensorId, pass.gridCols, pass.sensor});
}

void QscanWriter::checkLine(int passId, const Scanline& l) const {
    if (!isOpen()) throw InvalidArgument("QscanWriter::append: " + m_path + " is closed");
    const DeclaredPass* d = nullptr;
    for (const auto& p : m_passes)
        if (p.passId == passId) d = &p;
    const std::string what = "QscanWriter::append: pass " + std::to_string(passId) + ", scanline " + std::to_string(l.id);
    if (!d) throw InvalidArgument(what + ": pass not declared (call declarePass first)");
    const std::size_t n = l.points.size();
    if (n > (std::size_t(1) << 25)) throw InvalidArgument(what + ": " + std::to_string(n) + " points exceed 2^25");
    if (l.hasQuality() && l.quality.size() != n)
        throw InvalidArgument(what + ": " + std::to_string(l.quality.size()) + " quality values for " + std::to_string(n) + " points");
    if (d->gridCols > 0 && n != std::size_t(d->gridCols))
        throw InvalidArgument(what + ": organized pass needs " + std::to_string(d->gridCols) + " points, got " + std::to_string(n));
    if (!std::isfinite(l.timestampS) || !l.laserOrigin.allFinite() || !l.fanDirection.allFinite() ||
        !l.planeNormal.allFinite() || !std::isfinite(l.stagePose.xMm) || !std::isfinite(l.stagePose.yMm) ||
        !std::isfinite(l.stagePose.aDeg))
        throw InvalidArgument(what + ": non-finite timestamp, stage pose or laser geometry");
    if (d->gridCols == 0)
        for (std::size_t k = 0; k < n; ++k)
            if (!l.points[k].allFinite())
                throw InvalidArgument(what + ": point " + std::to_string(k) + " is not finite");
}

std::uint32_t QscanWriter::encodeLineHeader(int passId, const Scanline& l, char* out) {
    const std::size_t n = l.points.size();
    const bool quality = l.hasQuality();
    std::string& b = m_record;  // scratch
    b.assign(kRecordPrefixBytes, '\0');
    put(b, std::int32_t(passId));
    put(b, quality ? kFlagQuality : 0u);
    put(b, std::int64_t(l.id));
    put(b, l.timestampS);
    put(b, l.sensorId);
    put(b, std::uint32_t(n));
    put(b, l.stagePose.xMm);
    put(b, l.stagePose.yMm);
    put(b, l.stagePose.aDeg);
    put3(b, l.laserOrigin);
    put3(b, l.fanDirection);
    put3(b, l.planeNormal);
    static_assert(sizeof(Eigen::Vector3f) == 12, "points are stored as packed float triples");
    const std::size_t ptsBytes = n * 12;
    const std::size_t qualBytes = quality ? n * 4 : 0;
    const std::uint32_t len = std::uint32_t(kLineFixedBytes + ptsBytes + qualBytes);
    std::memcpy(b.data(), &kTagLine, 4);
    std::memcpy(b.data() + 4, &len, 4);
    const std::uint32_t pcrc = crc32(b.data(), 8);
    std::memcpy(b.data() + 8, &pcrc, 4);
    std::uint32_t crc = crc32(b.data() + kRecordPrefixBytes, kLineFixedBytes);
    crc = crc32(reinterpret_cast<const char*>(l.points.data()), ptsBytes, crc);
    crc = crc32(reinterpret_cast<const char*>(l.quality.data()), qualBytes, crc);
    std::memcpy(out, b.data(), kRecordPrefixBytes + kLineFixedBytes);
    return crc;
}

void QscanWriter::append(int passId, const Scanline& l) {
    const QscanLineRef one{passId, &l};
    appendBatch(&one, 1);
}

void QscanWriter::appendBatch(const QscanLineRef* lines, std::size_t count) {
    if (count == 0) return;
    if (!lines) throw InvalidArgument("QscanWriter::appendBatch: null lines for a batch of " + std::to_string(count));
    for (std::size_t k = 0; k < count; ++k) {
        if (!lines[k].line) throw InvalidArgument("QscanWriter::appendBatch: line " + std::to_string(k) + " of the batch is null");
        checkLine(lines[k].passId, *lines[k].line);
    }
    // Prefix + fixed fields + CRC per record in one buffer (stable while the iovecs point into
    // it); the point and quality arrays go to the kernel straight from the scanlines.
    constexpr std::size_t kHead = kRecordPrefixBytes + kLineFixedBytes;
    constexpr std::size_t kSlot = kHead + kRecordSuffixBytes;
    m_batchHeaders.resize(count * kSlot);
    m_batchIov.resize(count * 4);
    std::uint64_t bytes = 0;
    for (std::size_t k = 0; k < count; ++k) {
        const Scanline& l = *lines[k].line;
        char* slot = m_batchHeaders.data() + k * kSlot;
        const std::uint32_t crc = encodeLineHeader(lines[k].passId, l, slot);
        std::memcpy(slot + kHead, &crc, 4);
        const std::size_t ptsBytes = l.points.size() * 12;
        const std::size_t qualBytes = l.hasQuality() ? l.quality.size() * 4 : 0;
        iovec* v = &m_batchIov[k * 4];
        v[0] = {slot, kHead};
        v[1] = {const_cast<Eigen::Vector3f*>(l.points.data()), ptsBytes};
        v[2] = {const_cast<float*>(l.quality.data()), qualBytes};
        v[3] = {slot + kHead, kRecordSuffixBytes};
        bytes += kSlot + ptsBytes + qualBytes;
    }
    // Well below IOV_MAX (1024) per call.
    constexpr std::size_t kRecordsPerWrite = 256;
    for (std::size_t k = 0; k < count; k += kRecordsPerWrite)
        writeAllV(&m_batchIov[k * 4], int(4 * std::min(kRecordsPerWrite, count - k)));
    m_fileBytes += bytes;
    m_records += count;
    if (m_options.fsyncEveryRecords > 0) {
        m_sinceSync += count;
        if (m_sinceSync >= std::uint64_t(m_options.fsyncEveryRecords)) sync();
    }
}

void QscanWriter::writeAllV(iovec* iov, int count) {
    for (;;) {
        const ssize_t w = ::writev(m_fd, iov, count);
        if (w < 0) {
            if (errno == EINTR) continue;
            failIo("write failed");
        }
        // A short write (signal, full disk) continues with the rest.
        std::size_t done = std::size_t(w);
        while (count > 0 && done >= iov[0].iov_len) {
            done -= iov[0].iov_len;
            ++iov;
            --count;
        }
        if (count == 0) return;
        iov[0].iov_base = static_cast<char*>(iov[0].iov_base) + done;
        iov[0].iov_len -= done;
    }
}

void QscanWriter::writePass(const ScanPass& pass) {
    declarePass(pass);
    for (const auto& l : pass.lines) append(pass.passId, l);
}

void QscanWriter::sync() {
    if (!isOpen()) return;
    if (::fsync(m_fd) != 0) failIo("fsync failed");
    m_sinceSync = 0;
}

void QscanWriter::close() {
    if (!isOpen()) return;
    const int fd = std::exchange(m_fd, -1);
    if (m_options.fsyncEveryRecords > 0 && ::fsync(fd) != 0) {
        ::close(fd);
        failIo("fsync failed");
    }
    if (::close(fd) != 0) failIo("close failed");
}

}  // namespace qs
