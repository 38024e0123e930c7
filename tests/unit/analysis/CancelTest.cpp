// Cancel takes effect inside meshCurvature and surfaceCurvatureOnGrid (polled per row block):
// a raised flag stops a large computation at the next block with qs::OperationCancelled and
// leaves no partial field.
#include "core/analysis/CurvatureField.h"
#include "core/analysis/MeshCurvature.h"
#include "core/common/ProgressSink.h"
#include "core/nurbs/KnotVector.h"
#include "core/nurbs/NurbsSurface.h"
#include "tests/unit/analysis/AnalysisTestGrids.h"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <condition_variable>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace qs {
namespace {

/// Cancels itself at the `cancelAt`-th progress call (1-based); counts the progress calls and the
/// polls after the cancel. Thread safe.
class CountingSink : public ProgressSink {
public:
    explicit CountingSink(int cancelAt) : m_cancelAt(cancelAt) {}
    void progress(double fraction, const std::string&) override {
        const int n = ++m_progressCalls;
        m_lastFraction = fraction;
        if (m_cancelled) ++m_progressAfterCancel;
        if (n == m_cancelAt) m_cancelled = true;
    }
    bool cancelled() const override { return m_cancelled.load(); }
    int progressCalls() const { return m_progressCalls.load(); }
    int progressAfterCancel() const { return m_progressAfterCancel.load(); }
    double lastFraction() const { return m_lastFraction.load(); }

private:
    int m_cancelAt;
    std::atomic<int> m_progressCalls{0}, m_progressAfterCancel{0};
    std::atomic<double> m_lastFraction{0.0};
    std::atomic<bool> m_cancelled{false};
};

QuadGrid largeWave(int rows, int cols) {
    return test::heightField(rows, cols, 0.1, [](double x, double y) { return std::sin(0.3 * x) * std::cos(0.2 * y); });
}

TEST(MeshCurvatureCancel, ASinkThatCancelsAfterNProgressCallsStopsAtTheNextRowBlock) {
    const QuadGrid g = largeWave(1200, 1000);  // 1.2 M knots, about 0.5 s of fitting
    CountingSink sink(4);  // call 1 is the 0 % report, then one per row block of 64 k knots
    CurvatureField out;
    try {
        meshCurvature(g, MeshCurvatureParams{}, out, &sink);
        FAIL() << "not cancelled";
    } catch (const OperationCancelled& e) {
        EXPECT_NE(std::string(e.what()).find("mesh curvature: cancelled after"), std::string::npos) << e.what();
    }
    EXPECT_EQ(sink.progressCalls(), 4);  // nothing after the block that saw the flag
    EXPECT_EQ(sink.progressAfterCancel(), 0);
    EXPECT_LT(sink.lastFraction(), 0.25);  // stopped early: 3 blocks of 65 rows of 1200
    EXPECT_EQ(out.size(), 0u);  // no partial field
    EXPECT_EQ(out.rows, 0);
}

TEST(MeshCurvatureCancel, ACancelFromAnotherThreadStopsBothWorkerThreads) {
    const QuadGrid g = largeWave(1500, 1000);
    // The other thread raises the flag once the computation reported progress (no sleeps: the
    // progress call itself wakes it).
    struct Sink : CancelFlag {
        std::mutex m;
        std::condition_variable cv;
        bool started = false;
        std::atomic<double> last{0.0};
        void progress(double fraction, const std::string&) override {
            last = fraction;
            if (fraction <= 0.0) return;
            std::lock_guard<std::mutex> lock(m);
            started = true;
            cv.notify_all();
        }
    } sink;
    std::thread canceller([&] {
        std::unique_lock<std::mutex> lock(sink.m);
        sink.cv.wait(lock, [&] { return sink.started; });
        sink.cancel();
    });
    MeshCurvatureParams p;
    p.threads = 2;
    EXPECT_THROW(meshCurvature(g, p, &sink), OperationCancelled);
    canceller.join();
    EXPECT_LT(sink.last.load(), 0.75);
    // Without a cancel the same call completes (and the flag does not stick to a new sink).
    CancelFlag fresh;
    const QuadGrid small = largeWave(60, 50);
    EXPECT_EQ(meshCurvature(small, p, &fresh).validCount(), small.validCount());
}

TEST(SurfaceCurvatureCancel, ACancelledGridEvaluationThrowsAndLeavesNoField) {
    // A bicubic patch z = wave, evaluated on a 1500 x 1500 parameter grid (2.25 M samples).
    const int n = 12;
    std::vector<Eigen::Vector3d> poles;
    for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) poles.emplace_back(double(i), double(j), std::sin(0.7 * i) * std::cos(0.5 * j));
    const NurbsSurface s(KnotVector::clampedUniform(3, n), KnotVector::clampedUniform(3, n), poles);
    std::vector<double> us(1500), vs(1500);
    for (std::size_t i = 0; i < us.size(); ++i) us[i] = vs[i] = double(i) / double(us.size() - 1);
    CountingSink sink(3);
    CurvatureField out;
    EXPECT_THROW(surfaceCurvatureOnGrid(s, us, vs, SurfaceCurvatureParams{}, out, &sink), OperationCancelled);
    EXPECT_EQ(sink.progressCalls(), 3);
    EXPECT_LT(sink.lastFraction(), 0.25);
    EXPECT_EQ(out.size(), 0u);
    // Not cancelled: every sample is evaluated and valid (the progress reaches 1).
    CountingSink never(1000000);
    const std::vector<double> few(us.begin(), us.begin() + 200);
    const CurvatureField f = surfaceCurvatureOnGrid(s, few, few, SurfaceCurvatureParams{}, &never);
    EXPECT_EQ(f.validCount(), few.size() * few.size());
    EXPECT_DOUBLE_EQ(never.lastFraction(), 1.0);
}

}  // namespace
}  // namespace qs
