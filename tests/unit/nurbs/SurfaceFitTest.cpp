#include "core/nurbs/ControlNetApproximation.h"
#include "core/nurbs/GridEvaluator.h"
#include "core/nurbs/GridParameterisation.h"
#include "core/nurbs/LeastSquaresFit.h"

#include "core/common/Error.h"
#include "core/common/ProgressSink.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <random>

namespace qs {
namespace {

/// Height field z = f(x, y) sampled on rows (y) x cols (x) with spacing hx, hy, centred at 0.
QuadGrid heightGrid(int rows, int cols, double hx, double hy, const std::function<double(double, double)>& f) {
    QuadGrid g(rows, cols);
    for (int r = 0; r < rows; ++r)
        for (int c = 0; c < cols; ++c) {
            const double x = (c - 0.5 * (cols - 1)) * hx, y = (r - 0.5 * (rows - 1)) * hy;
            g.setKnot(r, c, Eigen::Vector3f(float(x), float(y), float(f(x, y))));
        }
    return g;
}

double sphereCap(double x, double y, double r) { return std::sqrt(r * r - x * x - y * y); }

TEST(GridParameterisation, AveragedChordsCompensateRectangularCells) {
    // Cells 1 mm along x (columns) and 3 mm along y (rows), with the second column pair 2 mm.
    QuadGrid g(4, 3);
    for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 3; ++c) g.setKnot(r, c, Eigen::Vector3f(c == 2 ? 3.0f : float(c), 3.0f * r, 0));
    const GridParameters p = gridParameters(g);
    EXPECT_NEAR(p.rowLengthMm, 9.0, 1e-6);
    EXPECT_NEAR(p.colLengthMm, 3.0, 1e-6);
    EXPECT_NEAR(p.rowParams[1], 1.0 / 3.0, 1e-12);
    EXPECT_NEAR(p.colParams[1], 1.0 / 3.0, 1e-7);
    EXPECT_DOUBLE_EQ(p.colParams[2], 1.0);
}

TEST(ControlNetApproximation, PlaneIsReproducedAndDummiesMakeUndefinedRegions) {
    QuadGrid g = heightGrid(30, 40, 0.5, 0.7, [](double x, double y) { return 0.2 * x - 0.1 * y + 3.0; });
    for (int r = 10; r < 20; ++r)
        for (int c = 12; c < 24; ++c) g.invalidate(r, c);
    const SurfaceFit fit = approximateControlNet(g);
    EXPECT_EQ(fit.method, FitMethod::ControlNet);
    EXPECT_EQ(fit.surface.poleCountU(), 30);
    EXPECT_EQ(fit.surface.poleCountV(), 40);
    // Linear precision of B-splines: a plane on a regular net is reproduced at the Greville points.
    EXPECT_LT(fit.maxDevMm, 1e-5);
    EXPECT_EQ(fit.deviationCount, g.validCount());
    // The centre of the hole (at least p+1 dummies in both directions) is undefined, never NaN.
    SurfaceDerivatives d;
    EXPECT_FALSE(fit.surface.evaluate(fit.rowParams[15], fit.colParams[18], d));
    EXPECT_TRUE(d.p.allFinite());
    EXPECT_FALSE(fit.spanValidAt(fit.rowParams[15], fit.colParams[18]));
    EXPECT_TRUE(fit.spanValidAt(fit.rowParams[3], fit.colParams[3]));
}

TEST(ControlNetApproximation, ShrinksASphereByTheDocumentedBias) {
    // Teutsch et al. use the grid as control net; for a bicubic net of spacing h on a sphere of
    // radius r the surface lies (p + 1) h^2 / (12 r) inside (docs/nurbs.md). Coarse grid: h = 2.5 mm.
    const double r = 50.0, h = 2.5;
    const QuadGrid g = heightGrid(21, 21, h, h, [r](double x, double y) { return sphereCap(x, y, r); });
    const SurfaceFit fit = approximateControlNet(g);
    const double predicted = 4.0 * h * h / (12.0 * r);
    const int c = 10;  // the apex knot, where x = y = 0 and the cell is exactly h x h
    SurfaceDerivatives d;
    ASSERT_TRUE(fit.surface.evaluate(fit.rowParams[std::size_t(c)], fit.colParams[std::size_t(c)], d, 0));
    const double shrink = r - d.p.z();
    EXPECT_NEAR(shrink, predicted, 0.05 * predicted);
    EXPECT_GT(fit.maxDevMm, 0.8 * predicted);
}

TEST(LeastSquaresFit, FitsASphereCapWithAHoleToMicrometres) {
    const double r = 50.0;
    QuadGrid g = heightGrid(100, 120, 0.4, 0.35, [r](double x, double y) { return sphereCap(x, y, r); });
    for (int row = 40; row < 55; ++row)
        for (int col = 50; col < 70; ++col) g.invalidate(row, col);
    LsqFitParams p;
    p.ctrlU = 20;
    p.ctrlV = 24;
    const SurfaceFit fit = fitLeastSquares(g, p);
    EXPECT_EQ(fit.stop, FitStop::Done);
    EXPECT_EQ(fit.deviationCount, g.validCount());
    EXPECT_LT(fit.maxDevMm, 2e-4);
    EXPECT_LT(fit.rmsDevMm, 5e-5);
    // Inside the hole the surface bridges smoothly onto the sphere.
    const Eigen::Vector3d inHole = fit.surface.point(fit.rowParams[47], fit.colParams[60]);
    EXPECT_NEAR(inHole.z(), sphereCap(inHole.x(), inHole.y(), r), 1e-3);
}

TEST(LeastSquaresFit, RefinementReachesTheToleranceAndSaysWhy) {
    const QuadGrid g = heightGrid(80, 80, 0.5, 0.5, [](double x, double y) {
        return 2.0 * std::sin(x / 3.0) * std::cos(y / 4.0);
    });
    LsqFitParams p;
    p.ctrlU = p.ctrlV = 6;
    p.toleranceMm = 1e-3;
    const SurfaceFit fit = fitLeastSquares(g, p);
    EXPECT_EQ(fit.stop, FitStop::ToleranceReached) << fit.message;
    EXPECT_LE(fit.maxDevMm, 1e-3);
    EXPECT_GT(fit.refinements, 0);
    p.maxRefinements = 1;
    p.toleranceMm = 1e-9;
    const SurfaceFit capped = fitLeastSquares(g, p);
    EXPECT_EQ(capped.stop, FitStop::MaxRefinements);
    EXPECT_GT(capped.maxDevMm, 1e-9);
}

TEST(LeastSquaresFit, AllSolversAgreeAndTilesKeepOneSmoothSurface) {
    QuadGrid g = heightGrid(90, 70, 0.5, 0.5, [](double x, double y) { return 0.01 * x * x + 0.02 * x * y + std::sin(y / 5); });
    for (int r = 30; r < 45; ++r)
        for (int c = 20; c < 40; ++c) g.invalidate(r, c);  // a hole across tile borders
    LsqFitParams p;
    p.ctrlU = 30;
    p.ctrlV = 24;
    p.solver = LsqSolver::SparseLdlt;
    const SurfaceFit ldlt = fitLeastSquares(g, p);
    p.solver = LsqSolver::ConjugateGradient;
    const SurfaceFit cg = fitLeastSquares(g, p);
    p.solver = LsqSolver::TiledCholesky;
    const SurfaceFit single = fitLeastSquares(g, p);  // one 30 x 24 tile: a direct solve
    p.tileSize = 9;  // 4 x 3 tiles, block Gauss-Seidel
    p.solverToleranceMm = 1e-10;
    const SurfaceFit tiled = fitLeastSquares(g, p);
    EXPECT_NE(tiled.message.find("12 tile(s)"), std::string::npos) << tiled.message;
    auto maxDiff = [](const SurfaceFit& a, const SurfaceFit& b) {
        double m = 0.0;
        for (std::size_t i = 0; i < a.surface.poles().size(); ++i)
            m = std::max(m, (a.surface.poles()[i] - b.surface.poles()[i]).norm());
        return m;
    };
    EXPECT_LT(maxDiff(ldlt, single), 1e-9);
    EXPECT_LT(maxDiff(ldlt, cg), 1e-6);
    EXPECT_LT(maxDiff(ldlt, tiled), 1e-6);
    EXPECT_NEAR(tiled.maxDevMm, ldlt.maxDevMm, 1e-6);
}

TEST(LeastSquaresFit, BadParametersGiveClearErrors) {
    const QuadGrid g = heightGrid(10, 10, 1, 1, [](double, double) { return 0.0; });
    LsqFitParams p;
    p.ctrlU = 3;  // not more than degree 3
    EXPECT_THROW(fitLeastSquares(g, p), InvalidArgument);
    p.ctrlU = 11;  // larger than the grid
    EXPECT_THROW(fitLeastSquares(g, p), InvalidArgument);
    p.ctrlU = 6;
    p.smoothing = -1;
    EXPECT_THROW(fitLeastSquares(g, p), InvalidArgument);
    // Enough valid knots, but the first columns of poles see no data at all.
    QuadGrid holes = heightGrid(20, 20, 1, 1, [](double, double) { return 0.0; });
    for (int r = 0; r < 20; ++r)
        for (int c = 0; c < 8; ++c) holes.invalidate(r, c);
    p.smoothing = 0.0;
    p.ctrlU = p.ctrlV = 8;
    try {
        fitLeastSquares(holes, p);
        FAIL() << "singular system accepted";
    } catch (const InvalidArgument& e) {
        EXPECT_NE(std::string(e.what()).find("singular"), std::string::npos) << e.what();
    }
    p.smoothing = 1e-3;
    EXPECT_NO_THROW(fitLeastSquares(holes, p));  // the smoothness term bridges the gap
    QuadGrid empty(10, 10);
    EXPECT_THROW(fitLeastSquares(empty), InvalidArgument);
    EXPECT_THROW(approximateControlNet(empty), InvalidArgument);
}

/// Raises its cancel flag at the `cancelAt`-th poll of cancelled() or progress call (1-based,
/// 0 = never) and counts both.
class CountingSink : public ProgressSink {
public:
    CountingSink(int cancelAtPoll, int cancelAtProgress) : m_atPoll(cancelAtPoll), m_atProgress(cancelAtProgress) {}
    void progress(double, const std::string&) override {
        if (++m_progress == m_atProgress) m_cancel = true;
    }
    bool cancelled() const override {
        if (++m_polls == m_atPoll) m_cancel = true;
        return m_cancel;
    }
    int polls() const { return m_polls; }

private:
    int m_atPoll, m_atProgress;
    int m_progress = 0;
    mutable int m_polls = 0;
    mutable bool m_cancel = false;
};

QuadGrid largeWavySheet() {
    return heightGrid(600, 600, 0.2, 0.2, [](double x, double y) { return std::sin(x / 7.0) * std::cos(y / 5.0); });
}

TEST(LeastSquaresFitCancel, InsideTheFirstRoundItThrowsAtThePollThatSawTheFlag) {
    const QuadGrid g = largeWavySheet();  // automatic 100 x 100 net: one tile, about 0.5 s of factoring
    // Poll 3: in the assembly of the normal equations (a poll per 109 rows of 600).
    CountingSink assembly(3, 0);
    EXPECT_THROW(fitLeastSquares(g, {}, &assembly), OperationCancelled);
    EXPECT_EQ(assembly.polls(), 3);
    // Poll 9: inside the band Cholesky factorisation of the tile (6 assembly polls before it).
    CountingSink factor(9, 0);
    try {
        fitLeastSquares(g, {}, &factor);
        FAIL() << "not cancelled";
    } catch (const OperationCancelled& e) {
        EXPECT_NE(std::string(e.what()).find("factoring"), std::string::npos) << e.what();
    }
    EXPECT_EQ(factor.polls(), 9);
}

TEST(LeastSquaresFitCancel, AfterAFullRoundTheLastCompleteFitIsReturned) {
    const QuadGrid g = heightGrid(80, 80, 0.5, 0.5, [](double x, double y) { return 2.0 * std::sin(x / 3.0) * std::cos(y / 4.0); });
    LsqFitParams p;
    p.ctrlU = p.ctrlV = 6;
    p.toleranceMm = 1e-6;  // several refinement rounds
    CountingSink sink(0, 2);  // progress call 2 starts round 1: cancel inside it
    const SurfaceFit fit = fitLeastSquares(g, p, &sink);
    EXPECT_EQ(fit.stop, FitStop::Cancelled) << fit.message;
    EXPECT_EQ(fit.refinements, 0);
    EXPECT_EQ(fit.surface.poleCountU(), 6);
    EXPECT_EQ(fit.surface.poleCountV(), 6);
    EXPECT_TRUE(std::isfinite(fit.maxDevMm));
    EXPECT_NE(fit.message.find("stop: cancelled"), std::string::npos) << fit.message;
}

}  // namespace
}  // namespace qs

#include "core/nurbs/SurfaceJson.h"

namespace qs {
namespace {

TEST(SurfaceJson, RoundTripKeepsTheSurfaceAndMasksAndRejectsBadFiles) {
    QuadGrid g = heightGrid(30, 25, 0.5, 0.5, [](double x, double y) { return 0.05 * x * y; });
    g.invalidate(10, 10);
    const SurfaceFit fit = approximateControlNet(g);
    const Json j = Json::parse(surfaceFitToJson(fit).dump());
    const SurfaceFit back = surfaceFitFromJson(j, "test.json");
    EXPECT_EQ(back.method, FitMethod::ControlNet);
    EXPECT_EQ(back.knotMask, fit.knotMask);
    EXPECT_EQ(back.spanMask, fit.spanMask);
    EXPECT_EQ(back.rowParams, fit.rowParams);
    for (double u : {0.1, 0.5, 0.93})
        for (double v : {0.2, 0.7}) EXPECT_EQ(back.surface.point(u, v), fit.surface.point(u, v));
    Json bad = j;
    bad.set("knots_u", Json(Json::Array{Json(0.0), Json(1.0)}));
    try {
        surfaceFitFromJson(bad, "bad.json");
        FAIL() << "bad knots accepted";
    } catch (const FormatError& e) {
        EXPECT_NE(std::string(e.what()).find("bad.json"), std::string::npos) << e.what();
    }
    Json nan = j;
    nan.set("weights", Json(Json::Array(fit.surface.poles().size(), Json(-1.0))));
    EXPECT_THROW(surfaceFitFromJson(nan, "w.json"), FormatError);
}

}  // namespace
}  // namespace qs
