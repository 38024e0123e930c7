// Faulting in reserved memory without writing it (prefaultWritable, GridPrefault): contents stay,
// and a grid faulted in by the helper thread fills its rows with (almost) no page faults, while
// the same fill of a fresh reservation takes one fault per page.

#include "core/common/MemoryAdvice.h"
#include "core/mesh/QuadGrid.h"
#include "core/session/GridPrefault.h"

#include <gtest/gtest.h>

#include <sys/resource.h>

#include <cstring>
#include <vector>

using namespace qs;

namespace {

long minorFaults() {
    rusage u{};
    getrusage(RUSAGE_THREAD, &u);
    return u.ru_minflt;
}

/// Page faults taken by growing `grid` to `rows` rows (every knot written once).
long faultsToFill(QuadGrid& grid, int rows) {
    const long f0 = minorFaults();
    grid.resizeRows(rows);
    return minorFaults() - f0;
}

constexpr int kRows = 400, kCols = 2048;  // 17 MB of knots, about 4200 small pages

}  // namespace

TEST(MemoryAdvice, PrefaultWritableKeepsTheContents) {
    std::vector<int> v(1u << 20);
    for (std::size_t i = 0; i < v.size(); ++i) v[i] = int(i * 7);
    if (!prefaultWritable(v.data() + 3, v.size() * sizeof(int) - 12)) GTEST_SKIP() << "no MADV_POPULATE_WRITE";
    for (std::size_t i = 0; i < v.size(); ++i) ASSERT_EQ(v[i], int(i * 7));
    EXPECT_FALSE(prefaultWritable(nullptr, 0));
}

TEST(GridPrefault, FaultedInGridFillsWithoutPageFaults) {
    {
        std::vector<char> probe(1u << 16);
        if (!prefaultWritable(probe.data(), probe.size())) GTEST_SKIP() << "no MADV_POPULATE_WRITE";
    }
    QuadGrid cold(0, kCols);
    cold.reserveRows(kRows, false);
    const long coldFaults = faultsToFill(cold, kRows);

    QuadGrid grid(3, kCols);  // rows already filled are left alone
    grid.setKnot(1, 5, Eigen::Vector3f(1.0f, 2.0f, 3.0f));
    grid.reserveRows(kRows, false);
    GridPrefault prefault(grid, 32);
    prefault.wait();
    EXPECT_TRUE(prefault.done());
    const long warmFaults = faultsToFill(grid, kRows);
    EXPECT_EQ(grid.position(1, 5), Eigen::Vector3f(1.0f, 2.0f, 3.0f));
    EXPECT_TRUE(grid.valid(1, 5));
    EXPECT_FALSE(grid.valid(kRows - 1, kCols - 1));
    // A fresh reservation faults once per small page (or per huge page with THP "always").
    EXPECT_LT(warmFaults, 20) << "cold fill took " << coldFaults;
    EXPECT_LT(warmFaults * 4, coldFaults + 1) << "cold fill took " << coldFaults;
    RecordProperty("cold_fill_faults", int(coldFaults));
    RecordProperty("prefaulted_fill_faults", int(warmFaults));
}

TEST(GridPrefault, FaultsInTheRowMetadataToo) {
    // One column and many rows: the row metadata (88 bytes per row, 35 MB here: above glibc's
    // largest mmap threshold, so always a fresh mapping) outweighs the knots. Appending the rows
    // one by one, as the mesher does, takes a fault per small page of it unless the helper
    // faulted it in.
    {
        std::vector<char> probe(1u << 16);
        if (!prefaultWritable(probe.data(), probe.size())) GTEST_SKIP() << "no MADV_POPULATE_WRITE";
    }
    constexpr int rows = 400000, cols = 1;
    const auto appendAll = [](QuadGrid& g) {
        const long f0 = minorFaults();
        for (int r = 0; r < rows; ++r) g.appendRowPositionsUnset();
        return minorFaults() - f0;
    };
    QuadGrid cold(0, cols);
    cold.reserveRows(rows, false);
    const long coldFaults = appendAll(cold);
    QuadGrid grid(0, cols);
    grid.reserveRows(rows, false);
    GridPrefault prefault(grid, 64);
    prefault.wait();
    const long warmFaults = appendAll(grid);
    EXPECT_GE(coldFaults, 4000) << "the cold appends should fault in the 35 MB of row metadata";
    EXPECT_LE(warmFaults, 8) << "cold appends took " << coldFaults;
    RecordProperty("cold_append_faults", int(coldFaults));
    RecordProperty("prefaulted_append_faults", int(warmFaults));
    EXPECT_EQ(grid.rowInfo(rows - 1).lineId, -1);
}

TEST(GridPrefault, StopsEarlyAndToleratesAnEmptyReservation) {
    QuadGrid grid(0, kCols);
    grid.reserveRows(kRows, false);
    {
        GridPrefault prefault(grid, 1);
        prefault.stop();
        prefault.stop();  // idempotent
    }
    QuadGrid none(5, 10);  // nothing reserved beyond its rows
    GridPrefault idle(none);
    idle.wait();
    EXPECT_TRUE(idle.done());
    grid.resizeRows(kRows);  // the storage is intact after an early stop
    EXPECT_FALSE(grid.valid(kRows - 1, 0));
    EXPECT_EQ(grid.gapId(kRows - 1, kCols - 1), -1);
}
