#pragma once
/// \file QscanWriter.h
/// Append-only writer of the .qscan journal (layout: QscanFormat.h, docs/formats.md): a versioned
/// header, then one length-prefixed, CRC32-checked record per pass declaration and per scanline.
/// Each record goes to the kernel (write()/writev(), not fsync) before append() returns, and a batch
/// of lines (appendBatch) before it returns, so after a crash the file holds every record appended
/// before it, possibly followed by one cut-off record that readQscan drops and reports. Not thread
/// safe: one writer per file, used from one thread.

#include "core/scan/ScanPass.h"

#include <cstdint>
#include <string>
#include <vector>

struct iovec;

namespace qs {

struct QscanWriteOptions {
    /// fsync() the file after every N records (0 = never; the page cache is flushed by the OS).
    /// N = 1 makes each record durable before append() returns, at a large cost in speed.
    int fsyncEveryRecords = 0;
    /// Free-form header text (e.g. session JSON), at most 1 MiB. Only used when creating a file.
    std::string metadata;
    /// Append mode: cut a torn tail (a record cut off by a crash) before appending. When false,
    /// opening a file with a torn tail throws FormatError.
    bool truncateTornTail = true;
};

/// One LINE record of a batch: the pass it belongs to and the line (not copied; it must stay
/// alive and unchanged until appendBatch returns).
struct QscanLineRef {
    int passId = 0;
    const Scanline* line = nullptr;
};

class QscanWriter {
public:
    enum class Mode {
        Create,  ///< create a new file or truncate an existing one, write the header
        Append,  ///< open an existing journal, validate every record, append after the last one
    };

    /// Opens path. Throws FormatError if it cannot be opened or, in Append mode, if it is not a
    /// valid journal (corrupt header or record: named with its index and byte offset).
    /// Throws InvalidArgument for bad options.
    QscanWriter(const std::string& path, Mode mode = Mode::Create, const QscanWriteOptions& options = {});
    ~QscanWriter();  ///< closes; errors are swallowed here, call close() to see them
    QscanWriter(QscanWriter&& other) noexcept;
    QscanWriter& operator=(QscanWriter&& other) noexcept;
    QscanWriter(const QscanWriter&) = delete;
    QscanWriter& operator=(const QscanWriter&) = delete;

    /// Writes a PASS record with pass's metadata (passId, sensorId, gridCols, sensor model; its
    /// lines are not written). Declaring a pass again with identical metadata is a no-op; with
    /// different metadata it throws InvalidArgument.
    void declarePass(const ScanPass& pass);
    /// Writes one LINE record. The pass must be declared. Throws InvalidArgument for an
    /// undeclared pass, more than 2^25 points, non-finite points in a non-organized pass, a
    /// point count != gridCols in an organized one, a quality array of the wrong size or
    /// non-finite geometry; FormatError if the write fails.
    void append(int passId, const Scanline& line);
    /// append() of `count` lines in order, handed to the kernel with one writev() per up to 256
    /// records (the point arrays are not copied) instead of one per record: the file is
    /// byte-identical to appending them one by one. Every line is checked first; on an invalid
    /// one nothing of the batch is written (InvalidArgument as for append). A crash during the
    /// call leaves a prefix of the batch's records, the last possibly cut off (dropped by
    /// readQscan). With fsyncEveryRecords = N > 0 the file is synced at the end of the batch once
    /// N or more records are unsynced.
    void appendBatch(const QscanLineRef* lines, std::size_t count);
    /// declarePass(pass) then append() of every line.
    void writePass(const ScanPass& pass);
    /// fsync() now.
    void sync();
    /// Closes the file (fsync first if fsyncEveryRecords > 0). Idempotent.
    void close();

    bool isOpen() const noexcept { return m_fd >= 0; }
    const std::string& path() const noexcept { return m_path; }
    /// Current file size in bytes (header + all records, including those of an appended file).
    std::uint64_t fileBytes() const noexcept { return m_fileBytes; }
    /// Records in the file (including those found when opening for append).
    std::uint64_t recordCount() const noexcept { return m_records; }

private:
    struct DeclaredPass {
        int passId;
        std::uint32_t sensorId;
        int gridCols;
        SensorModel sensor;
    };
    void writeRecord(std::uint32_t tag);
    /// Checks a line for append(); throws InvalidArgument naming pass, scanline and problem.
    void checkLine(int passId, const Scanline& line) const;
    /// Writes prefix + fixed fields (kRecordPrefixBytes + kLineFixedBytes) to `out`; returns the
    /// CRC of the payload (fixed fields, points, quality).
    std::uint32_t encodeLineHeader(int passId, const Scanline& line, char* out);
    void writeAll(const char* data, std::size_t n);
    void writeAllV(iovec* iov, int count);
    [[noreturn]] void failIo(const std::string& what) const;

    std::string m_path;
    QscanWriteOptions m_options;
    int m_fd = -1;
    std::uint64_t m_fileBytes = 0;
    std::uint64_t m_records = 0;
    std::uint64_t m_sinceSync = 0;
    std::vector<DeclaredPass> m_passes;
    std::string m_record;  ///< reused record buffer: prefix + payload + CRC
    std::string m_batchHeaders;   ///< appendBatch: per record prefix + fixed fields + CRC
    std::vector<iovec> m_batchIov;  ///< appendBatch: 4 per record (scratch, not moved)
};

}  // namespace qs
