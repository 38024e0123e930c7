// The session's pooled scanlines and memory advice: the conversion into a recycled scanline is
// bit-identical to toScanline, and recycled scanlines come back clean with their capacity.

#include "core/common/MemoryAdvice.h"
#include "core/session/ScanlinePool.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <vector>

using namespace qs;

namespace {

LineProfile planeProfile(int n, float depthMm, std::int64_t seq) {
    LineProfile p;
    p.sequence = seq;
    p.sensorId = 1;
    p.timestampS = 12.5 + 0.001 * double(seq);
    for (int i = 0; i < n; ++i) {
        ProfilePoint q;
        q.lateralMm = float(250.0 * std::tan((-25.0 + 50.0 * i / double(n - 1)) * 3.14159265358979 / 180.0));
        q.depthMm = depthMm + 0.01f * float(i % 7);
        q.intensity = 200.0f;
        q.quality = float(i % 11) / 10.0f;
        p.points.push_back(q);
    }
    return p;
}

SensorGeometry tiltedGeometry() {
    SensorGeometry g;
    g.laserOrigin = Eigen::Vector3d(3.0, -2.0, 250.0);
    g.fanDirection = Eigen::Vector3d(0.1, 0.0, -1.0).normalized();
    g.planeNormal = Eigen::Vector3d(1.0, 0.0, 0.1).normalized();
    return g;
}

bool sameBits(const Scanline& a, const Scanline& b) {
    auto eq3 = [](const Eigen::Vector3d& x, const Eigen::Vector3d& y) { return std::memcmp(x.data(), y.data(), 24) == 0; };
    return a.id == b.id && a.timestampS == b.timestampS && a.sensorId == b.sensorId && a.stagePose.xMm == b.stagePose.xMm &&
           a.stagePose.yMm == b.stagePose.yMm && a.stagePose.aDeg == b.stagePose.aDeg && eq3(a.laserOrigin, b.laserOrigin) &&
           eq3(a.fanDirection, b.fanDirection) && eq3(a.planeNormal, b.planeNormal) && a.points.size() == b.points.size() &&
           a.quality.size() == b.quality.size() &&
           std::memcmp(a.points.data(), b.points.data(), a.points.size() * sizeof(Eigen::Vector3f)) == 0 &&
           std::memcmp(a.quality.data(), b.quality.data(), a.quality.size() * sizeof(float)) == 0;
}

}  // namespace

TEST(ScanlinePool, ConversionIntoARecycledScanlineIsBitIdenticalToToScanline) {
    const SensorGeometry geo = tiltedGeometry();
    StageKinematics kin;
    kin.axisDirection = Eigen::Vector3d(0.0, 1.0, 0.02).normalized();
    kin.axisPoint = Eigen::Vector3d(1.0, 0.0, 40.0);
    auto pool = std::make_shared<ScanlinePool>(4);
    // A long line first, then shorter and longer ones into the same (recycled) buffers.
    const int sizes[] = {2048, 100, 2048, 0, 3000};
    for (int k = 0; k < 5; ++k) {
        const LineProfile prof = planeProfile(sizes[k], 240.0f + float(k), k);
        const StagePose pose{-12.25 + k, 3.5, 37.0 * k};
        const Scanline ref = toScanline(prof, geo, kin, pose);
        std::shared_ptr<Scanline> line = pool->acquire();
        toScanlineInto(prof, geo, kin, pose, *line);
        EXPECT_TRUE(sameBits(*line, ref)) << "line " << k << " of " << sizes[k] << " points";
    }
}

TEST(ScanlinePool, ReleasedScanlinesComeBackResetWithTheirCapacity) {
    auto pool = std::make_shared<ScanlinePool>(2);
    const Eigen::Vector3f* data = nullptr;
    {
        std::shared_ptr<Scanline> a = pool->acquire();
        a->id = 7;
        a->timestampS = 3.0;
        a->sensorId = 2;
        a->stagePose.xMm = 5.0;
        a->laserOrigin = Eigen::Vector3d(1, 2, 3);
        a->points.assign(2048, Eigen::Vector3f(1, 2, 3));
        a->quality.assign(2048, 0.5f);
        data = a->points.data();
        std::shared_ptr<const Scanline> shared = a;  // as it travels through the queues
        a.reset();
        EXPECT_EQ(pool->freeCount(), 0u) << "released while still referenced";
    }
    EXPECT_EQ(pool->freeCount(), 1u);
    std::shared_ptr<Scanline> b = pool->acquire();
    EXPECT_EQ(pool->freeCount(), 0u);
    const Scanline fresh;
    EXPECT_EQ(b->id, fresh.id);
    EXPECT_EQ(b->timestampS, fresh.timestampS);
    EXPECT_EQ(b->sensorId, fresh.sensorId);
    EXPECT_EQ(b->stagePose.xMm, fresh.stagePose.xMm);
    EXPECT_EQ(b->laserOrigin, fresh.laserOrigin);
    EXPECT_EQ(b->fanDirection, fresh.fanDirection);
    EXPECT_EQ(b->planeNormal, fresh.planeNormal);
    EXPECT_TRUE(b->points.empty());
    EXPECT_TRUE(b->quality.empty());
    EXPECT_GE(b->points.capacity(), 2048u);
    EXPECT_GE(b->quality.capacity(), 2048u);
    b->points.resize(2048);
    EXPECT_EQ(b->points.data(), data) << "the buffer was not reused";
    // At most maxFree are kept; a scanline outliving its pool is simply deleted.
    {
        auto x = pool->acquire(), y = pool->acquire(), z = pool->acquire();
    }
    EXPECT_EQ(pool->freeCount(), 2u);
    std::shared_ptr<Scanline> orphan = pool->acquire();
    pool.reset();
    orphan.reset();  // no pool left: deleted (ASan/valgrind would flag a leak or a use after free)
}

TEST(MemoryAdvice, HugePageAdviceKeepsTheContents) {
    std::vector<float> v(3u << 20);  // 12 MiB: several whole 2 MiB pages inside
    for (std::size_t i = 0; i < v.size(); ++i) v[i] = float(i % 1000);
    adviseHugePages(v.data(), v.size() * sizeof(float));  // may be refused (no THP): never an error
    for (std::size_t i = 0; i < v.size(); i += 4099) ASSERT_EQ(v[i], float(i % 1000));
    EXPECT_FALSE(adviseHugePages(v.data(), 4096)) << "less than one aligned huge page";
    EXPECT_FALSE(adviseHugePages(nullptr, 0));
}
