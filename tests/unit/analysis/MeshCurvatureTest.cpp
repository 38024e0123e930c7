#include "core/analysis/MeshCurvature.h"

#include "core/common/Error.h"
#include "tests/unit/analysis/AnalysisTestGrids.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <iostream>
#include <vector>

namespace qs {
namespace {

TEST(MeshCurvature, SphereCapFromTheQuadricFit) {
    const double r = 50.0;
    const QuadGrid g = test::heightField(81, 81, 0.5, [r](double x, double y) { return std::sqrt(r * r - x * x - y * y); });
    const CurvatureField f = meshCurvature(g);
    ASSERT_EQ(f.validCount(), g.validCount());
    for (int i = 10; i < 71; i += 5)
        for (int j = 10; j < 71; j += 5) {
            const std::size_t k = f.index(i, j);
            // n = +z on the cap's outside, which bends away: H = -1/r. The float positions
            // (1e-6 mm at 50 mm) limit the accuracy to about 0.5 %.
            EXPECT_NEAR(f.mean[k] * r, -1.0, 5e-3);
            EXPECT_NEAR(f.gaussian[k] * r * r, 1.0, 1e-2);
            EXPECT_GT(f.normal[k].z(), 0.8f);
        }
}

TEST(MeshCurvature, SaddleAndInvalidKnots) {
    QuadGrid g = test::heightField(41, 41, 0.05, [](double x, double y) { return x * x - y * y; });
    g.invalidate(20, 21);
    const CurvatureField f = meshCurvature(g, MeshCurvatureParams{1, 6, {}, 2});
    const std::size_t o = f.index(20, 20);
    ASSERT_TRUE(f.valid[o]);
    EXPECT_NEAR(f.gaussian[o], -4.0, 0.02);
    EXPECT_NEAR(f.mean[o], 0.0, 0.01);
    EXPECT_FALSE(f.valid[f.index(20, 21)]);
    EXPECT_THROW(meshCurvature(g, MeshCurvatureParams{0, 8, {}, 1}), InvalidArgument);
}

// A dense, noisy scan (0.1 mm along the rows, 0.35 mm across, 0.02 mm rms noise on a sphere of
// r = 50 mm, like the simulated demo): the 5 x 5 knot window spans +-0.2 x +-0.7 mm, where the
// noise outweighs the curvature (the median K is far off); the window set to +-2.5 mm by the
// knot spacing (meshCurvatureWindow: strides 13 and 4, still 25 samples) recovers K = 1/r^2 and
// H = -1/r.
TEST(MeshCurvature, WindowInMillimetresOnADenseNoisyScan) {
    const double r = 50.0;
    const int rows = 115, cols = 401;
    std::uint32_t seed = 7;
    auto noise = [&] {  // uniform, sigma = 0.02 mm
        seed = seed * 1664525u + 1013904223u;
        return ((seed >> 8) * (1.0 / 16777216.0) - 0.5) * 0.02 * std::sqrt(12.0);
    };
    QuadGrid g(rows, cols), clean(rows, cols);
    for (int i = 0; i < rows; ++i)
        for (int j = 0; j < cols; ++j) {
            const double x = (i - 0.5 * (rows - 1)) * 0.35, y = (j - 0.5 * (cols - 1)) * 0.1;
            const double z = std::sqrt(r * r - x * x - y * y);
            clean.setKnot(i, j, Eigen::Vector3f(float(x), float(y), float(z)));
            g.setKnot(i, j, Eigen::Vector3f(float(x), float(y), float(z + noise())));
        }
    const GridSpacing sp = gridSpacing(clean);
    EXPECT_NEAR(sp.alongRowMm, 0.1, 0.005);
    EXPECT_NEAR(sp.acrossRowsMm, 0.35, 0.0175);

    auto medians = [&](const CurvatureField& f, double& k, double& h, double& kIqr) {
        std::vector<double> ks, hs;
        for (int i = 15; i < rows - 15; ++i)
            for (int j = 30; j < cols - 30; ++j) {
                const std::size_t n = f.index(i, j);
                if (!f.valid[n]) continue;
                ks.push_back(f.gaussian[n]);
                hs.push_back(f.mean[n]);
            }
        ASSERT_GT(ks.size(), 20000u);
        std::sort(ks.begin(), ks.end());
        std::sort(hs.begin(), hs.end());
        k = ks[ks.size() / 2];
        h = hs[hs.size() / 2];
        kIqr = ks[3 * ks.size() / 4] - ks[ks.size() / 4];
    };
    const double kRef = 1.0 / (r * r);
    double k = 0, h = 0, iqr = 0;
    medians(meshCurvature(g), k, h, iqr);
    std::cout << "5 x 5 knots: median K r^2 = " << k / kRef << ", H r = " << h * r << ", K IQR r^2 = " << iqr / kRef << "\n";
    EXPECT_GT(std::fabs(k - kRef), 0.3 * kRef) << "the 5 x 5 knot window was expected to fail here";
    EXPECT_GT(iqr, 2.0 * kRef);

    const MeshCurvatureParams wide = meshCurvatureWindow(g, 2.5);
    EXPECT_EQ(wide.radius, 2);
    EXPECT_EQ(wide.colStride, 13);  // ceil(2.5 / (2 x 0.1004)): the noise lengthens the spacing a little
    EXPECT_EQ(wide.rowStride, 4);   // ceil(2.5 / (2 x 0.36)): the sphere's slope too
    medians(meshCurvature(g, wide), k, h, iqr);
    std::cout << "window +-2.5 mm: median K r^2 = " << k / kRef << ", H r = " << h * r << ", K IQR r^2 = " << iqr / kRef << "\n";
    EXPECT_NEAR(k, kRef, 0.03 * kRef);
    EXPECT_NEAR(h, -1.0 / r, 0.01 / r);
    EXPECT_LT(iqr, 0.5 * kRef);

    // The automatic window from the noise (0.02 mm): +-2 mm, strides 10 and 3.
    EXPECT_NEAR(gridNoiseMm(g), 0.02, 0.002);
    EXPECT_LT(gridNoiseMm(clean), 0.001);
    const MeshCurvatureParams autoWindow = meshCurvatureAuto(g);
    EXPECT_EQ(autoWindow.colStride, 10);
    EXPECT_EQ(autoWindow.rowStride, 3);
    medians(meshCurvature(g, autoWindow), k, h, iqr);
    std::cout << "automatic window: median K r^2 = " << k / kRef << ", H r = " << h * r << ", K IQR r^2 = " << iqr / kRef << "\n";
    EXPECT_NEAR(k, kRef, 0.05 * kRef);
    EXPECT_NEAR(h, -1.0 / r, 0.01 / r);
    // A noise-free grid keeps the knot window.
    EXPECT_EQ(meshCurvatureAuto(clean).colStride, 1);
    EXPECT_EQ(meshCurvatureAuto(clean).rowStride, 1);

    EXPECT_THROW(meshCurvatureWindow(g, 0.0), InvalidArgument);
    EXPECT_THROW(meshCurvatureWindow(g, std::nan("")), InvalidArgument);
    MeshCurvatureParams bad;
    bad.colStride = 0;
    EXPECT_THROW(meshCurvature(g, bad), InvalidArgument);
}

}  // namespace
}  // namespace qs
