// NURBS surfaces to CAD and back: IGES entity 128 (QuadScan's writer) and STEP (OpenCASCADE), read
// back through OpenCASCADE (IGESControl_Reader / STEPControl_Reader); degrees, knots, weights and
// evaluated points must agree to 1e-9 relative.

#include "app/exchange/OcctExport.h"
#include "core/io/FileBytes.h"
#include "core/io/IgesWriter.h"
#include "core/mesh/QuadGrid.h"
#include "core/nurbs/ControlNetApproximation.h"
#include "core/nurbs/LeastSquaresFit.h"
#include "core/nurbs/NurbsConics.h"

#include "ExchangeTestUtil.h"

#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

namespace qs {
namespace {

using exchangetest::expectError;
using exchangetest::tempPath;

/// A wavy 40 x 50 grid (mm), optionally with a 6 x 8 hole of invalid knots.
QuadGrid wavyGrid(bool hole) {
    QuadGrid g(40, 50);
    for (int r = 0; r < 40; ++r)
        for (int c = 0; c < 50; ++c) {
            if (hole && r >= 15 && r < 21 && c >= 20 && c < 28) continue;
            const double x = 2.0 * c, y = 2.5 * r;
            g.setKnot(r, c, Eigen::Vector3f(float(x), float(y), float(5.0 * std::sin(0.08 * x) * std::cos(0.05 * y))));
        }
    return g;
}

struct Case {
    std::string name;
    NurbsSurface surface;
};

std::vector<Case> cases() {
    LsqFitParams lp;
    lp.ctrlU = 9;
    lp.ctrlV = 11;
    return {{"sphere", makeSphere(Eigen::Vector3d(10, -20, 30), 25.0)},
            {"cylinder", makeCylinder(Eigen::Vector3d(0, 0, -5), 12.5, 40.0)},
            {"lsq_fit", fitLeastSquares(wavyGrid(false), lp).surface},
            {"controlnet_fit", approximateControlNet(wavyGrid(false)).surface}};
}

double extent(const NurbsSurface& s) {
    double e = 1.0;
    for (const auto& p : s.poles()) e = std::max(e, p.norm());
    return e;
}

/// Same degrees, knots and points; weights equal up to one common factor (a rational surface is
/// unchanged by scaling all weights, and CAD readers may normalise them).
void expectSameSurface(const NurbsSurface& a, const NurbsSurface& b, const std::string& what) {
    SCOPED_TRACE(what);
    ASSERT_EQ(b.degreeU(), a.degreeU());
    ASSERT_EQ(b.degreeV(), a.degreeV());
    ASSERT_EQ(b.poleCountU(), a.poleCountU());
    ASSERT_EQ(b.poleCountV(), a.poleCountV());
    for (std::size_t k = 0; k < a.knotsU().knots().size(); ++k) EXPECT_NEAR(b.knotsU().knots()[k], a.knotsU().knots()[k], 1e-12);
    for (std::size_t k = 0; k < a.knotsV().knots().size(); ++k) EXPECT_NEAR(b.knotsV().knots()[k], a.knotsV().knots()[k], 1e-12);
    const double f = b.weight(0, 0) / a.weight(0, 0);
    const double size = extent(a);
    for (int i = 0; i < a.poleCountU(); ++i)
        for (int j = 0; j < a.poleCountV(); ++j) {
            EXPECT_NEAR(b.weight(i, j), f * a.weight(i, j), 1e-12 * f) << "weight (" << i << ", " << j << ")";
            EXPECT_LE((b.pole(i, j) - a.pole(i, j)).norm(), 1e-12 * size) << "pole (" << i << ", " << j << ")";
        }
    double worst = 0.0;
    for (int i = 0; i <= 10; ++i)
        for (int j = 0; j <= 10; ++j) {
            const double u = a.knotsU().first() + (a.knotsU().last() - a.knotsU().first()) * i / 10.0;
            const double v = a.knotsV().first() + (a.knotsV().last() - a.knotsV().first()) * j / 10.0;
            worst = std::max(worst, (b.point(u, v) - a.point(u, v)).norm());
        }
    EXPECT_LE(worst, 1e-9 * size) << "max point deviation " << worst << " mm";
}

TEST(IgesWriter, RecordsAreEightyColumnsInSectionOrderWithConsistentTerminate) {
    IgesWriteParams p;
    p.timestamp = "20261214.020000";
    const std::string text = formatIges({makeSphere(Eigen::Vector3d::Zero(), 5.0), makeCylinder(Eigen::Vector3d::Zero(), 1, 2)}, p);
    std::istringstream in(text);
    std::string line, order;
    int counts[256] = {};
    while (std::getline(in, line)) {
        ASSERT_EQ(line.size(), 80u) << line;
        const char s = line[72];
        ASSERT_NE(std::string("SGDPT").find(s), std::string::npos) << line;
        if (order.empty() || order.back() != s) order += s;
        ++counts[int(s)];
        EXPECT_EQ(std::stoi(line.substr(73)), counts[int(s)]) << "sequence number of " << line;
    }
    EXPECT_EQ(order, "SGDPT");
    EXPECT_EQ(counts[int('D')], 4) << "two records per entity";
    char term[40];
    std::snprintf(term, sizeof term, "S%7dG%7dD%7dP%7d", counts[int('S')], counts[int('G')], counts[int('D')], counts[int('P')]);
    EXPECT_EQ(text.substr(text.size() - 81, 32), term);
    // The first DE record: entity 128, parameter pointer 1; P records point back to DE 1 / DE 3.
    const std::size_t d = text.find("     128       1");
    EXPECT_NE(d, std::string::npos);
    EXPECT_NE(text.find("128,8,4,2,2,1,0,0,0,0,"), std::string::npos) << "sphere: 9 x 5 poles, degree 2 x 2, closed in u, rational";
    EXPECT_NE(text.find("2HMM"), std::string::npos);
    EXPECT_NE(text.find("15H20261214.020000"), std::string::npos);
}

TEST(IgesWriter, ZeroWeightsAreRefusedUnlessAReplacementIsGiven) {
    const NurbsSurface holed = approximateControlNet(wavyGrid(true)).surface;
    ASSERT_GT(zeroWeightCount(holed), 0u) << "the hole gives dummy poles";
    expectError<InvalidArgument>([&] { (void)formatIges({holed}); },
                                 {"zero-weight (dummy) poles", "the first at (", "zeroWeightReplacement"});
    IgesWriteParams p;
    p.zeroWeightReplacement = 1e-6;
    EXPECT_NO_THROW((void)formatIges({holed}, p));
    p.zeroWeightReplacement = -1;
    expectError<InvalidArgument>([&] { (void)formatIges({holed}, p); }, {"zeroWeightReplacement", "-1"});
    expectError<InvalidArgument>([&] { (void)formatIges({}); }, {"no surface"});
    expectError<FormatError>([&] { writeIges({makeSphere(Eigen::Vector3d::Zero(), 1)}, "/nonexistent/dir/x.igs"); }, {"/nonexistent/dir/x.igs"});
}

TEST(CadRoundTrip, IgesOfOursAndStepOfOcctReadBackThroughOpenCascade) {
    if (!exchange::occtAvailable()) GTEST_SKIP() << "built without OpenCASCADE";
    for (const Case& c : cases()) {
        const std::string igs = tempPath(c.name + ".igs"), stp = tempPath(c.name + ".step");
        writeIges({c.surface}, igs);
        exchange::writeStep({c.surface}, stp);
        const auto fromIges = exchange::readCadSurfaces(igs);
        ASSERT_EQ(fromIges.size(), 1u) << c.name;
        expectSameSurface(c.surface, fromIges[0], c.name + " via IGES");
        const auto fromStep = exchange::readCadSurfaces(stp);
        ASSERT_EQ(fromStep.size(), 1u) << c.name;
        expectSameSurface(c.surface, fromStep[0], c.name + " via STEP");
    }
}

TEST(CadRoundTrip, SeveralSurfacesAndZeroWeightReplacement) {
    if (!exchange::occtAvailable()) GTEST_SKIP() << "built without OpenCASCADE";
    const auto cs = cases();
    const std::vector<NurbsSurface> two{cs[0].surface, cs[2].surface};
    const std::string igs = tempPath("two.igs"), stp = tempPath("two.stp");
    writeIges(two, igs);
    exchange::writeStep(two, stp);
    for (const std::string& f : {igs, stp}) {
        const auto back = exchange::readCadSurfaces(f);
        ASSERT_EQ(back.size(), 2u) << f;
        expectSameSurface(two[0], back[0], f + " #0");
        expectSameSurface(two[1], back[1], f + " #1");
    }
    // A fitted surface with dummy poles: exported with weight 1e-6 for them. Where the original is
    // fully supported the CAD surface stays within ~1e-6 x the dummy pole offsets of it.
    const NurbsSurface holed = approximateControlNet(wavyGrid(true)).surface;
    expectError<InvalidArgument>([&] { exchange::writeStep({holed}, tempPath("h.step")); }, {"zero-weight", "zeroWeightReplacement"});
    exchange::StepWriteParams sp;
    sp.zeroWeightReplacement = 1e-6;
    const std::string hs = tempPath("h.step");
    exchange::writeStep({holed}, hs, sp);
    const NurbsSurface back = exchange::readCadSurfaces(hs).at(0);
    EXPECT_EQ(zeroWeightCount(back), 0u);
    const auto support = holed.spanSupport();
    const auto spansU = holed.knotsU().nonEmptySpans(), spansV = holed.knotsV().nonEmptySpans();
    double worst = 0.0;
    int compared = 0;
    for (std::size_t a = 0; a < spansU.size(); ++a)
        for (std::size_t b = 0; b < spansV.size(); ++b) {
            if (support[a * spansV.size() + b] != 2) continue;
            const double u = 0.5 * (holed.knotsU()[spansU[a]] + holed.knotsU()[spansU[a] + 1]);
            const double v = 0.5 * (holed.knotsV()[spansV[b]] + holed.knotsV()[spansV[b] + 1]);
            worst = std::max(worst, (back.point(u, v) - holed.point(u, v)).norm());
            ++compared;
        }
    EXPECT_GT(compared, 100);
    EXPECT_LE(worst, 1e-9 * extent(holed));
}

TEST(CadRoundTrip, BadFilesGiveFormatErrors) {
    if (!exchange::occtAvailable()) GTEST_SKIP() << "built without OpenCASCADE";
    expectError<FormatError>([&] { (void)exchange::readCadSurfaces(tempPath("x.obj")); }, {"x.obj", "expected a .step"});
    const std::string junk = tempPath("junk.step");
    writeFileBytes(junk, "this is not STEP\n");
    expectError<FormatError>([&] { (void)exchange::readCadSurfaces(junk); }, {junk, "could not read the STEP file"});
    expectError<FormatError>([&] { exchange::writeStep({makeSphere(Eigen::Vector3d::Zero(), 1)}, "/nonexistent/dir/x.step"); },
                             {"/nonexistent/dir/x.step", "could not write"});
}

}  // namespace
}  // namespace qs
