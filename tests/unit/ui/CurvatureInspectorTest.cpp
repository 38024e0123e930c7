// Curvature inspection of a sphere cap (radius 50 mm, exact knots on a 121 x 121 grid): the
// legend shows the range of K around 1/r^2, the probe at the pixel of the cap's top reports K
// within 2 % of 1/r^2 through the NURBS surface, and the CSV export lists the probe.
#include "UiTestSupport.h"

#include "core/common/Error.h"
#include "core/common/ProgressSink.h"
#include "ui/models/CurvatureModel.h"
#include "ui/views/CurvatureInspector.h"
#include "ui/views/CurvatureView.h"
#include "ui/widgets/HistogramWidget.h"

#include <QFile>
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <string>

namespace qs {
namespace {

constexpr double kR = 50.0;

// Knots exactly on the sphere |p| = kR above x, y in [-30, 30] mm (0.5 mm steps).
QuadGrid sphereCap() {
    QuadGrid g(121, 121);
    for (int r = 0; r < g.rows(); ++r)
        for (int c = 0; c < g.cols(); ++c) {
            const double x = -30.0 + 0.5 * c, y = -30.0 + 0.5 * r;
            g.setKnot(r, c, Eigen::Vector3f(float(x), float(y), float(std::sqrt(kR * kR - x * x - y * y))));
        }
    return g;
}

TEST(CurvatureInspector, SphereLegendRangeAndProbeAtClickedPixel) {
    ui::CurvatureInspector insp;
    insp.resize(1000, 700);
    insp.show();
    insp.setGrid(sphereCap(), "sphere cap");
    ASSERT_TRUE(test::waitUntil([&] { return !insp.computing() && insp.model(); }, 120000));
    ASSERT_TRUE(insp.model()->hasSurface()) << insp.model()->surfaceMessage();
    const double r = kR, expectedK = 1.0 / (r * r);

    insp.setSource(ui::CurvatureSource::Surface);
    insp.setQuantity(ui::CurvatureQuantity::Gaussian);
    insp.setClamp(true);
    insp.setRange(0.9 * expectedK, 1.1 * expectedK);
    auto legend = insp.view()->legendRange();
    EXPECT_NEAR(legend.first, 0.9 * expectedK, 1e-7);
    EXPECT_NEAR(legend.second, 1.1 * expectedK, 1e-7);
    // Auto range (2-98 % quantiles): K = 1/r^2 everywhere on the cap.
    insp.autoRange();
    legend = insp.view()->legendRange();
    EXPECT_NEAR(legend.first, expectedK, 0.02 * expectedK);
    EXPECT_NEAR(legend.second, expectedK, 0.02 * expectedK);
    insp.setSymmetric(true);
    legend = insp.view()->legendRange();
    EXPECT_DOUBLE_EQ(legend.first, -legend.second);
    int histTotal = 0;
    for (int n : insp.histogram()->counts()) histTotal += n;
    EXPECT_GT(histTotal, 1000);

    insp.setSymmetric(false);
    insp.autoRange();
    // Click the pixel where the cap's top (0, 0, r) projects.
    const QImage frame = insp.grabView();
    frame.save(test::artefactDir() + "/curvature_sphere.png");
    const QPoint px = insp.view()->projectToPixel(Eigen::Vector3d(0, 0, r)).toPoint();
    const auto pick = insp.view()->pickAtPixel(px);
    ASSERT_TRUE(pick.has_value());
    EXPECT_NEAR(pick->z(), r, 0.5);
    const ui::ProbeSample p = insp.probeAt(*pick);
    ASSERT_TRUE(p.valid);
    EXPECT_EQ(p.source, "surface");
    EXPECT_NEAR(p.gaussian, expectedK, 0.02 * expectedK);
    EXPECT_NEAR(std::abs(p.mean), 1.0 / r, 0.02 / r);
    EXPECT_NEAR(std::abs(p.normal.z()), 1.0, 0.01);
    EXPECT_NEAR((p.pointMm - Eigen::Vector3d(0, 0, r)).norm(), 0.0, 0.5);
    ASSERT_EQ(insp.probes().size(), 1u);

    const QString csv = test::artefactDir() + "/probes.csv";
    ASSERT_TRUE(insp.exportProbes(csv));
    QFile f(csv);
    ASSERT_TRUE(f.open(QIODevice::ReadOnly));
    const QList<QByteArray> lines = f.readAll().trimmed().split('\n');
    ASSERT_EQ(lines.size(), 2);
    EXPECT_TRUE(lines[0].startsWith("index,source,x,y,z,nx,ny,nz,K,H,k1,k2"));
    EXPECT_TRUE(lines[1].startsWith("0,surface,"));
    insp.grab().save(test::artefactDir() + "/curvature_inspector.png");
}

TEST(CurvatureModel, MeshSourceOnSphereAndCsvOfNoProbe) {
    ui::CurvatureModel::Params params;
    params.fitSurface = false;
    const auto model = ui::CurvatureModel::compute(sphereCap(), params);
    EXPECT_FALSE(model->hasSurface());
    const ui::ProbeSample p = model->probe(Eigen::Vector3d(0.1, 0.1, kR + 1.0));
    ASSERT_TRUE(p.valid);
    EXPECT_EQ(p.source, "mesh");
    EXPECT_NEAR(p.pointMm.z(), kR, 1e-3);
    EXPECT_NEAR(p.gaussian, 1.0 / (kR * kR), 0.02 / (kR * kR))
        << "k1 " << p.k1 << " k2 " << p.k2 << " at " << p.pointMm.transpose() << " n " << p.normal.transpose();
    EXPECT_EQ(ui::probesToCsv({}), "index,source,x,y,z,nx,ny,nz,K,H,k1,k2,distance_mm,u,v\n");
    EXPECT_THROW(ui::CurvatureModel::compute(QuadGrid(3, 3), params), InvalidArgument);
}

// Cancel raised in any stage (mesh curvature, fit, surface curvature: each polls per row block)
// gives a cancelled model with nothing partial in it; a later computation is complete.
TEST(CurvatureModel, CancelInEveryStageGivesACancelledModelWithoutResults) {
    // Raises the flag at the first progress report of `stage` and counts the reports after it.
    struct StageSink : ProgressSink {
        std::string stage;
        std::atomic<bool> flag{false};
        std::atomic<int> after{0};
        void progress(double, const std::string& s) override {
            if (flag) ++after;
            if (s == stage) flag = true;
        }
        bool cancelled() const override { return flag; }
    };
    for (const char* stage : {"mesh curvature", "least-squares fit", "curvature"}) {
        StageSink sink;
        sink.stage = stage;
        const auto model = ui::CurvatureModel::compute(sphereCap(), {}, &sink);
        ASSERT_TRUE(sink.flag) << stage;
        EXPECT_TRUE(model->cancelled()) << stage;
        EXPECT_EQ(model->surfaceMessage(), "cancelled") << stage;
        EXPECT_FALSE(model->hasSurface()) << stage;
        EXPECT_EQ(model->field(ui::CurvatureSource::Mesh).size(), 0u) << stage;
        EXPECT_EQ(model->field(ui::CurvatureSource::Surface).size(), 0u) << stage;
        EXPECT_TRUE(model->values(ui::CurvatureQuantity::Gaussian, ui::CurvatureSource::Mesh).empty()) << stage;
        EXPECT_FALSE(model->probe(Eigen::Vector3d(0, 0, kR)).valid) << stage;
        EXPECT_EQ(sink.after.load(), 0) << stage << ": the stage went on after the cancel";
    }
    CancelFlag never;
    const auto model = ui::CurvatureModel::compute(sphereCap(), {}, &never);
    EXPECT_FALSE(model->cancelled());
    EXPECT_TRUE(model->hasSurface()) << model->surfaceMessage();
    EXPECT_EQ(model->field(ui::CurvatureSource::Surface).size(), model->grid().knotCount());
}

// A view taller than wide (beside the inspector panel), its grid set before it was shown: the
// whole plate is in view, and the legend has its own strip on the right that no mesh pixel enters.
TEST(CurvatureView, LegendBesideTheMeshAndTheWholeMeshInATallView) {
    QuadGrid plate(141, 201);  // 100 x 70 mm, 0.5 mm steps
    for (int r = 0; r < plate.rows(); ++r)
        for (int c = 0; c < plate.cols(); ++c) plate.setKnot(r, c, Eigen::Vector3f(-50.0f + 0.5f * c, -35.0f + 0.5f * r, 0.0f));
    ui::CurvatureView view;
    view.setGrid(plate);
    view.setValues(std::vector<float>(plate.knotCount(), 0.5f), 0.0, 1.0, true, QStringLiteral("K"));
    view.resize(420, 700);
    view.show();
    ASSERT_TRUE(test::waitUntil([&] { return view.isVisible(); }, 5000));
    const QImage frame = view.grabFrame();
    ASSERT_GT(frame.width(), 300);
    const int strip = int(0.8 * frame.width());
    for (const Eigen::Vector3d& corner : {Eigen::Vector3d(-50, -35, 0), Eigen::Vector3d(50, -35, 0), Eigen::Vector3d(-50, 35, 0),
                                         Eigen::Vector3d(50, 35, 0)}) {
        const QPointF px = view.projectToPixel(corner);
        EXPECT_GE(px.x(), 0.0) << corner.transpose();
        EXPECT_LT(px.x(), strip) << corner.transpose();
        EXPECT_GE(px.y(), 0.0) << corner.transpose();
        EXPECT_LT(px.y(), frame.height()) << corner.transpose();
    }
    // The legend's red top (the colour of the range's maximum; the plate is mid-range) lies in
    // the strip only; the plate covers a good part of the rest.
    std::size_t redLeft = 0, redStrip = 0, meshLeft = 0;
    for (int y = 0; y < frame.height(); ++y)
        for (int x = 0; x < frame.width(); ++x) {
            const QColor c = frame.pixelColor(x, y);
            const bool red = c.red() > 200 && c.green() < 60 && c.blue() < 60;
            (x < strip ? redLeft : redStrip) += red;
            meshLeft += x < strip && !test::colorNear(c, ui::kBackgroundColor, 12);
        }
    EXPECT_EQ(redLeft, 0u);
    EXPECT_GT(redStrip, 100u);
    EXPECT_GT(double(meshLeft) / double(strip * frame.height()), 0.15);
}

}  // namespace
}  // namespace qs
