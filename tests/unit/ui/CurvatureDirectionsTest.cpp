// Inspection additions: principal-direction glyphs on a cylinder (r = 20 mm, axis y: |k| = 1/r
// around, 0 along the axis), and cancelling a long curvature + surface fit through the
// progress dialog (the inspector is usable again at once and computes the next mesh).
#include "UiTestSupport.h"

#include "ui/views/CurvatureInspector.h"
#include "ui/views/CurvatureView.h"
#include "ui/widgets/TaskProgressDialog.h"

#include <QPushButton>
#include <QTimer>
#include <gtest/gtest.h>

#include <cmath>

namespace qs {
namespace {

constexpr double kR = 20.0;

// Knots exactly on the cylinder x^2 + z^2 = r^2 (axis y): rows along y (0.5 mm), columns around
// (angles -60..60 deg), so the grid normal points away from the axis.
QuadGrid cylinder(int rows = 81, int cols = 81) {
    QuadGrid g(rows, cols);
    for (int r = 0; r < rows; ++r)
        for (int c = 0; c < cols; ++c) {
            const double a = (-60.0 + 120.0 * c / (cols - 1)) * M_PI / 180.0, y = -20.0 + 0.5 * r;
            g.setKnot(r, c, Eigen::Vector3f(float(kR * std::sin(a)), float(y), float(kR * std::cos(a))));
        }
    return g;
}

// A wavy 900 x 900 sheet: the fit needs several refinement rounds (long enough to cancel).
QuadGrid largeWavySheet() {
    QuadGrid g(900, 900);
    for (int r = 0; r < g.rows(); ++r)
        for (int c = 0; c < g.cols(); ++c) {
            const double x = 0.1 * c, y = 0.1 * r;
            g.setKnot(r, c, Eigen::Vector3f(float(x), float(y), float(2.0 * std::sin(x * 0.7) * std::cos(y * 0.5))));
        }
    return g;
}

std::size_t countColor(const QImage& image, const ui::Rgb& rgb) {
    std::size_t n = 0;
    for (int y = 0; y < image.height(); ++y)
        for (int x = 0; x < image.width(); ++x) n += test::colorNear(image.pixelColor(x, y), rgb, 8);
    return n;
}

TEST(CurvatureDirections, GlyphsFollowThePrincipalDirectionsOfACylinder) {
    ui::CurvatureInspector insp;
    insp.resize(1000, 700);
    insp.show();
    insp.setGrid(cylinder(), "cylinder r 20");
    ASSERT_TRUE(test::waitUntil([&] { return !insp.computing() && insp.model(); }, 120000));
    insp.setSource(ui::CurvatureSource::Mesh);
    const QImage before = insp.grabView();
    EXPECT_EQ(countColor(before, ui::CurvatureView::kDir2Color), 0u);
    EXPECT_EQ(insp.view()->glyphSegments(), 0u);

    insp.setDirectionsVisible(true);
    const ui::DirectionGlyphs& g = insp.glyphs();
    ASSERT_GT(g.points.size(), 100u);
    EXPECT_EQ(insp.view()->glyphSegments(), 2 * g.points.size());
    EXPECT_GT(g.lengthMm, 0.5);
    const Eigen::Vector3d axis = Eigen::Vector3d::UnitY();
    std::size_t checked = 0;
    for (std::size_t i = 0; i < g.points.size(); ++i) {
        // Away from the border (the quadric window is one-sided there).
        if (std::abs(g.points[i].y()) > 17.0 || std::abs(std::atan2(g.points[i].x(), g.points[i].z())) > 50.0 * M_PI / 180.0)
            continue;
        ++checked;
        // One principal curvature is 1/r in magnitude, the other 0; k1 >= k2.
        const bool k1Around = std::abs(g.k1[i]) > std::abs(g.k2[i]);
        const Eigen::Vector3d& around = k1Around ? g.dir1[i] : g.dir2[i];
        const Eigen::Vector3d& along = k1Around ? g.dir2[i] : g.dir1[i];
        EXPECT_NEAR(std::abs(k1Around ? g.k1[i] : g.k2[i]), 1.0 / kR, 0.02 / kR) << i;
        EXPECT_NEAR(k1Around ? g.k2[i] : g.k1[i], 0.0, 0.02 / kR) << i;
        EXPECT_GT(std::abs(along.dot(axis)), 0.999) << i;
        // Around = the circle's tangent at the point: perpendicular to the axis and the radius.
        const Eigen::Vector3d radial = Eigen::Vector3d(g.points[i].x(), 0.0, g.points[i].z()).normalized();
        EXPECT_LT(std::abs(around.dot(axis)), 0.01) << i;
        EXPECT_LT(std::abs(around.dot(radial)), 0.01) << i;
    }
    EXPECT_GT(checked, 50u);

    const QImage after = insp.grabView();
    after.save(test::artefactDir() + "/curvature_directions.png");
    EXPECT_GT(countColor(after, ui::CurvatureView::kDir2Color), 200u);
    EXPECT_GT(countColor(after, ui::CurvatureView::kDir1Color), 200u);
    // A glyph is drawn where its knot projects (the sampled knot nearest the top of the cylinder).
    std::size_t top = 0;
    for (std::size_t i = 0; i < g.points.size(); ++i)
        if (g.points[i].head<2>().norm() < g.points[top].head<2>().norm()) top = i;
    const QPointF centre = insp.view()->projectToPixel(g.points[top]);
    bool nearGlyph = false;
    for (int dy = -3; dy <= 3 && !nearGlyph; ++dy)
        for (int dx = -3; dx <= 3 && !nearGlyph; ++dx) {
            const QPoint p = centre.toPoint() + QPoint(dx, dy);
            if (after.rect().contains(p))
                nearGlyph = test::colorNear(after.pixelColor(p), ui::CurvatureView::kDir1Color, 8) ||
                            test::colorNear(after.pixelColor(p), ui::CurvatureView::kDir2Color, 8);
        }
    EXPECT_TRUE(nearGlyph);

    insp.setDirectionsVisible(false);
    EXPECT_EQ(insp.view()->glyphSegments(), 0u);
    EXPECT_EQ(countColor(insp.grabView(), ui::CurvatureView::kDir2Color), 0u);
}

TEST(CurvatureDirections, CancellingALongFitLeavesTheInspectorUsable) {
    QWidget window;
    window.resize(1100, 750);
    auto* insp = new ui::CurvatureInspector(&window);
    insp->resize(1100, 750);
    window.show();
    bool cancelledSignal = false;
    QObject::connect(insp, &ui::CurvatureInspector::computeCancelled, [&] { cancelledSignal = true; });
    insp->setGrid(largeWavySheet(), "large sheet");
    ASSERT_TRUE(insp->computing());
    // The progress dialog of the computation, with its sink.
    ui::TaskProgressDialog* dialog = nullptr;
    ASSERT_TRUE(test::waitUntil([&] { return (dialog = window.findChild<ui::TaskProgressDialog*>()) != nullptr; }, 10000));
    // Cancel as the button does, while the worker runs (it has not finished: the fit of 0.8 M knots
    // takes much longer than reaching this line).
    QPushButton* cancel = dialog->findChild<QPushButton*>();
    ASSERT_NE(cancel, nullptr);
    cancel->click();
    EXPECT_TRUE(cancelledSignal);
    EXPECT_FALSE(insp->computing());
    EXPECT_EQ(insp->model(), nullptr);
    // The event loop runs: a zero timer fires, and the next computation succeeds.
    bool timerFired = false;
    QTimer::singleShot(0, [&] { timerFired = true; });
    ASSERT_TRUE(test::waitUntil([&] { return timerFired; }, 5000));
    insp->setGrid(cylinder(41, 41), "cylinder");
    ASSERT_TRUE(test::waitUntil([&] { return !insp->computing() && insp->model(); }, 120000));
    EXPECT_EQ(insp->model()->grid().rows(), 41);
}

}  // namespace
}  // namespace qs
