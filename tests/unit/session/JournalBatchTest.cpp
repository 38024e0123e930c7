// The session journals its lines in batches (QscanWriter::appendBatch, one writev per batch):
// the file must be byte-identical to appending the lines one by one, keep the crash-recovery
// behaviour (a cut-off last record is dropped, every earlier one read back), and write nothing
// of a batch with an invalid line.

#include "core/common/Error.h"
#include "core/io/Crc32.h"
#include "core/io/QscanReader.h"
#include "core/io/QscanWriter.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <string>
#include <vector>

using namespace qs;
namespace fs = std::filesystem;

namespace {

std::string tempFile(const std::string& name) {
    const fs::path p = fs::path(testing::TempDir()) / ("qs_journal_batch_" + name + ".qscan");
    fs::remove(p);
    return p.string();
}

std::string bytesOf(const std::string& path) {
    std::ifstream f(path, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
}

ScanPass passOf(int id, std::uint32_t sensor) {
    ScanPass p;
    p.passId = id;
    p.sensorId = sensor;
    p.sensor.name = "sensor" + std::to_string(sensor);
    p.sensor.fanMinDeg = -25;
    p.sensor.fanMaxDeg = 25;
    p.sensor.nominalPointsPerLine = 64;
    return p;
}

Scanline lineOf(std::int64_t id, std::uint32_t sensor, int points, bool quality) {
    Scanline l;
    l.id = id;
    l.sensorId = sensor;
    l.timestampS = 100.0 + 0.0005 * double(id);
    l.stagePose = {0.05 * double(id), -1.0, 45.0};
    l.laserOrigin = Eigen::Vector3d(0.05 * double(id), 0, 250);
    l.fanDirection = Eigen::Vector3d(0, 0, -1);
    l.planeNormal = Eigen::Vector3d(1, 0, 0);
    for (int i = 0; i < points; ++i) {
        l.points.emplace_back(float(id) * 0.05f, float(i) - 32.0f, 0.001f * float(i * i));
        if (quality) l.quality.push_back(float(i % 10) / 9.0f);
    }
    return l;
}

}  // namespace

TEST(JournalBatch, BatchedFileIsByteIdenticalToOneRecordPerAppend) {
    // Two interleaved passes (two sensors), lines with and without quality, an empty line (a
    // missed capture), and batches of 1, 7 and 600 records (600 > 256: several writev calls).
    std::vector<Scanline> lines;
    std::vector<int> pass;
    for (int k = 0; k < 608; ++k) {
        lines.push_back(lineOf(k / 2, std::uint32_t(k % 2), k % 50 == 3 ? 0 : 64, k % 3 != 0));
        pass.push_back(k % 2 == 0 ? 100 : 101);
    }
    const std::string one = tempFile("one"), batched = tempFile("batched");
    {
        QscanWriter w(one);
        w.declarePass(passOf(100, 0));
        w.declarePass(passOf(101, 1));
        for (std::size_t k = 0; k < lines.size(); ++k) w.append(pass[k], lines[k]);
        w.close();
    }
    std::uint64_t records = 0, bytes = 0;
    {
        QscanWriter w(batched);
        w.declarePass(passOf(100, 0));
        w.declarePass(passOf(101, 1));
        std::vector<QscanLineRef> refs;
        for (std::size_t k = 0; k < lines.size(); ++k) refs.push_back({pass[k], &lines[k]});
        w.appendBatch(refs.data(), 1);
        w.appendBatch(refs.data() + 1, 7);
        w.appendBatch(refs.data() + 8, 600);
        w.appendBatch(refs.data(), 0);  // no-op
        records = w.recordCount();
        bytes = w.fileBytes();
        w.close();
    }
    const std::string a = bytesOf(one), b = bytesOf(batched);
    ASSERT_EQ(a.size(), b.size());
    EXPECT_TRUE(a == b) << "the batched journal differs from the per-record one";
    // The previous writer (one writev per record, before appendBatch existed: commit e034247)
    // wrote this same input as 646286 bytes with this CRC-32; append() now goes through
    // appendBatch, so this pins both paths to the old bytes.
    EXPECT_EQ(b.size(), 646286u);
    EXPECT_EQ(crc32(b.data(), b.size()), 0xe2f4862bu);
    EXPECT_EQ(records, 2u + lines.size());
    EXPECT_EQ(bytes, std::uint64_t(b.size()));
    const QscanReadResult r = readQscan(batched);
    EXPECT_EQ(r.scanlineCount(), lines.size());
    EXPECT_EQ(r.droppedTailBytes, 0u);
}

TEST(JournalBatch, ACutOffBatchKeepsEveryCompleteRecord) {
    // A crash in the middle of a batch's writev: the file ends inside a record. Every record
    // before it is recovered, the cut one is dropped and reported.
    std::vector<Scanline> lines;
    for (int k = 0; k < 20; ++k) lines.push_back(lineOf(k, 0, 64, true));
    const std::string path = tempFile("torn");
    std::uint64_t afterTen = 0;
    {
        QscanWriter w(path);
        w.declarePass(passOf(7, 0));
        std::vector<QscanLineRef> refs;
        for (const auto& l : lines) refs.push_back({7, &l});
        w.appendBatch(refs.data(), 10);
        afterTen = w.fileBytes();
        w.appendBatch(refs.data() + 10, 10);
        w.close();
    }
    // Cut inside the 16th line record (5 complete records of the second batch).
    const std::uint64_t recordBytes = (fs::file_size(path) - afterTen) / 10;
    fs::resize_file(path, afterTen + 5 * recordBytes + recordBytes / 2);
    const QscanReadResult r = readQscan(path);
    ASSERT_EQ(r.passes.size(), 1u);
    ASSERT_EQ(r.passes[0].lines.size(), 15u);
    for (std::size_t k = 0; k < 15; ++k) {
        EXPECT_EQ(r.passes[0].lines[k].id, lines[k].id);
        EXPECT_EQ(r.passes[0].lines[k].points, lines[k].points);
        EXPECT_EQ(r.passes[0].lines[k].quality, lines[k].quality);
    }
    EXPECT_EQ(r.droppedTailBytes, recordBytes / 2);
    // Appending again cuts the torn tail and continues after record 15.
    {
        QscanWriter w(path, QscanWriter::Mode::Append);
        const QscanLineRef ref{7, &lines[15]};
        w.appendBatch(&ref, 1);
    }
    EXPECT_EQ(readQscan(path).passes[0].lines.size(), 16u);
}

TEST(JournalBatch, ABatchWithAnInvalidLineWritesNothing) {
    std::vector<Scanline> lines;
    for (int k = 0; k < 4; ++k) lines.push_back(lineOf(k, 0, 64, false));
    lines[2].timestampS = std::numeric_limits<double>::quiet_NaN();
    const std::string path = tempFile("invalid");
    QscanWriter w(path);
    w.declarePass(passOf(7, 0));
    const std::uint64_t before = w.fileBytes();
    std::vector<QscanLineRef> refs;
    for (const auto& l : lines) refs.push_back({7, &l});
    try {
        w.appendBatch(refs.data(), refs.size());
        FAIL() << "accepted a non-finite timestamp";
    } catch (const InvalidArgument& e) {
        EXPECT_NE(std::string(e.what()).find("pass 7, scanline 2: non-finite timestamp"), std::string::npos) << e.what();
    }
    const QscanLineRef undeclared{8, &lines[0]};
    EXPECT_THROW(w.appendBatch(&undeclared, 1), InvalidArgument);
    EXPECT_THROW(w.appendBatch(nullptr, 2), InvalidArgument);
    EXPECT_EQ(w.fileBytes(), before);
    w.close();
    EXPECT_EQ(fs::file_size(path), before);
}
