// The live preview against snapshots of the simulated sphere sample (core/sim: a planted hole):
// incremental row-chunk updates reproduce the mesh, the gap is drawn in the gap colour where its
// centre projects, the mesh is drawn in its pass colour, the background stays background.
#include "UiTestSupport.h"

#include "core/analysis/MeshCurvature.h"
#include "core/common/Error.h"
#include "core/mesh/QuadMesher.h"
#include "core/sim/ScanSimulator.h"
#include "ui/views/PreviewMeshLayer.h"
#include "ui/views/PreviewView.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

namespace qs {
namespace {

class PreviewLod : public ::testing::TestWithParam<std::size_t> {};

// Full resolution (budget above the mesh size) and a coarse level of detail (stride 4).
INSTANTIATE_TEST_SUITE_P(Budgets, PreviewLod, ::testing::Values(std::size_t(10000000), std::size_t(30000)));

TEST_P(PreviewLod, IncrementalSnapshotsShowTheMeshAndHighlightThePlantedGap) {
    const auto snapshots = test::simulatedSnapshots(16);
    ASSERT_GT(snapshots.size(), 4u);
    ui::PreviewView view;
    view.setKnotBudget(GetParam());
    view.resize(800, 600);
    view.show();
    ASSERT_TRUE(test::waitUntil([&] { return view.isVisible(); }, 5000));
    for (const auto& s : snapshots) {
        view.applySnapshot(*s);
        const auto& u = s->meshes[0];
        // Only the chunks holding the changed rows (and the row shared with the previous chunk).
        const int chunksSpanned = (u.rowStart + u.rowCount - 1) / ui::PreviewMeshLayer::kChunkRows -
                                  std::max(0, (u.rowStart - 1) / ui::PreviewMeshLayer::kChunkRows) + 1;
        // (A level-of-detail change rebuilds every chunk once: not with the full budget.)
        if (GetParam() > 1000000) {
            EXPECT_LE(view.frameStats().lastChunksRebuilt, chunksSpanned);
        }
    }
    // The mirror equals the batch mesh of the same pass.
    const ScanPass pass = sampleScan("sphere");
    QuadMesher mesher(MesherParams{}, pass.sensor);
    for (const auto& l : pass.lines) mesher.push(l);
    mesher.finish();
    const QuadGrid* grid = view.meshGrid(0);
    ASSERT_NE(grid, nullptr);
    ASSERT_EQ(grid->rows(), mesher.grid().rows());
    ASSERT_EQ(grid->cols(), mesher.grid().cols());
    EXPECT_EQ(grid->validity(), mesher.grid().validity());
    EXPECT_EQ(grid->gapIds(), mesher.grid().gapIds());
    const auto* gaps = view.meshGaps(0);
    ASSERT_NE(gaps, nullptr);
    ASSERT_EQ(gaps->size(), mesher.gaps().size());
    ASSERT_GE(gaps->size(), 1u);

    view.resetCamera();
    const QImage frame = view.grabFrame();
    frame.save(test::artefactDir() + QStringLiteral("/preview_synthetic_budget%1.png").arg(GetParam()));
    ASSERT_FALSE(frame.isNull());
    // The planted hole (core/sim sample "sphere": radius 5 mm at (-50, 20, 0) on the floor);
    // the other gaps are camera shadows behind the sphere, hidden by it in this view.
    int planted = 0;
    for (const Gap& g : *gaps) {
        if ((g.centroidMm - Eigen::Vector3d(-50, 20, 0)).norm() > 1.5) continue;
        ++planted;
        EXPECT_NEAR(g.areaMm2, M_PI * 25.0, 0.2 * M_PI * 25.0);
        const QPointF px = view.projectToPixel(g.centroidMm);
        ASSERT_TRUE(frame.rect().contains(px.toPoint())) << "gap " << g.id;
        EXPECT_TRUE(test::colorNear(frame.pixelColor(px.toPoint()), ui::kGapColor, 10))
            << "gap " << g.id << " at pixel " << px.x() << "," << px.y() << " is " << frame.pixelColor(px.toPoint()).name().toStdString();
    }
    EXPECT_EQ(planted, 1);
    // A measured knot far from every gap is drawn lit in the pass colour (not background, not gap).
    const int r = grid->rows() / 2;
    int c = 0;
    while (c < grid->cols() && !grid->valid(r, c)) ++c;
    c += 5;
    ASSERT_TRUE(grid->valid(r, c));
    const QPoint meshPx = view.projectToPixel(grid->position(r, c).cast<double>()).toPoint();
    const QColor meshColor = frame.pixelColor(meshPx);
    EXPECT_FALSE(test::colorNear(meshColor, ui::kBackgroundColor, 6)) << meshColor.name().toStdString();
    EXPECT_FALSE(test::colorNear(meshColor, ui::kGapColor, 40));
    EXPECT_TRUE(test::colorNear(frame.pixelColor(2, 2), ui::kBackgroundColor, 2));
    EXPECT_GT(test::colorFraction(frame, ui::kGapColor, 10), 0.0);
}

TEST(PreviewView, FocusGapCentresTheCameraOnIt) {
    const auto snapshots = test::simulatedSnapshots(64);
    ui::PreviewView view;
    view.resize(640, 480);
    view.show();
    for (const auto& s : snapshots) view.applySnapshot(*s);
    const auto* gaps = view.meshGaps(0);
    ASSERT_TRUE(gaps && !gaps->empty());
    const Gap* biggest = &gaps->front();
    for (const Gap& g : *gaps) if (g.knots > biggest->knots) biggest = &g;
    EXPECT_FALSE(view.focusGap(0, 9999));
    ASSERT_TRUE(view.focusGap(0, biggest->id));
    const QImage frame = view.grabFrame();
    frame.save(test::artefactDir() + "/preview_focus_gap.png");
    const QPointF px = view.projectToPixel(biggest->centroidMm);
    EXPECT_NEAR(px.x(), frame.width() / 2.0, 2.0);
    EXPECT_NEAR(px.y(), frame.height() / 2.0, 2.0);
    // Zoomed in: the gap fills a good part of the frame.
    EXPECT_GT(test::colorFraction(frame, ui::kGapColor, 10), 0.01);
}

// Two sensors of a pass measure the same surface, each with its own noise: sensor 0 is drawn
// wherever it measured (sensor 1 only where it alone did), not a pixel-by-pixel interleaving of
// the two noisy surfaces. The sensors' colours differ in saturation (passColor: sensor 1 is the
// lighter tint), which shading does not change.
TEST(PreviewView, OverlappingSensorsShowSensorZeroWhereBothMeasured) {
    const int rows = 100, cols = 120;
    std::uint32_t seed = 12345;
    auto noise = [&] {  // uniform in [-0.05, 0.05] mm, deterministic
        seed = seed * 1664525u + 1013904223u;
        return float((seed >> 8) * (1.0 / 16777216.0) * 0.1 - 0.05);
    };
    auto snapshot = std::make_shared<SessionSnapshot>();
    for (int sensor : {0, 1}) {
        MeshRowsUpdate u;
        u.meshId = sensor;
        u.pass = 0;
        u.sensor = sensor;
        u.rows = u.rowCount = rows;
        u.cols = cols;
        for (int r = 0; r < rows; ++r)
            for (int c = 0; c < cols; ++c) {
                const float x = 0.5f * float(c - cols / 2), y = 0.5f * float(r - rows / 2);
                u.positions.emplace_back(x, y, -0.002f * (x * x + y * y) + noise());
                // sensor 0: columns [0, 80), sensor 1: [40, 120); both: [40, 80)
                u.valid.push_back(sensor == 0 ? c < 80 : c >= 40);
                u.gapIds.push_back(-1);
            }
        u.finished = true;
        snapshot->meshes.push_back(std::move(u));
    }
    ui::PreviewView view;
    view.resize(800, 600);
    view.show();
    ASSERT_TRUE(test::waitUntil([&] { return view.isVisible(); }, 5000));
    view.applySnapshot(*snapshot);
    view.resetCamera();
    const QImage frame = view.grabFrame();
    frame.save(test::artefactDir() + "/preview_two_sensors_overlap.png");
    const ui::Rgb c0 = ui::passColor(0, 0), c1 = ui::passColor(0, 1);
    auto saturation = [](int r, int g, int b) {
        const int hi = std::max({r, g, b}), lo = std::min({r, g, b});
        return hi > 0 ? double(hi - lo) / double(hi) : 0.0;
    };
    const double s0 = saturation(c0[0], c0[1], c0[2]), s1 = saturation(c1[0], c1[1], c1[2]);
    ASSERT_GT(s0 - s1, 0.1);
    const double split = 0.5 * (s0 + s1);
    // Fraction of the pixels of the knots in columns [c0, c1) (rows 10..90) drawn in sensor 0's colour.
    auto sensor0Fraction = [&](int colBegin, int colEnd) {
        int n = 0, zero = 0;
        for (int r = 10; r < 90; r += 2)
            for (int c = colBegin; c < colEnd; ++c) {
                const Eigen::Vector3d p(0.5 * (c - cols / 2), 0.5 * (r - rows / 2), -0.002 * 0.25 * ((c - cols / 2) * (c - cols / 2) + (r - rows / 2) * (r - rows / 2)));
                const QPoint px = view.projectToPixel(p).toPoint();
                if (!frame.rect().contains(px)) continue;
                const QColor q = frame.pixelColor(px);
                ++n;
                zero += saturation(q.red(), q.green(), q.blue()) > split;
            }
        EXPECT_GT(n, 500) << "columns " << colBegin << ".." << colEnd << " not in view";
        return double(zero) / double(std::max(n, 1));
    };
    EXPECT_GT(sensor0Fraction(5, 35), 0.98);   // sensor 0 alone
    EXPECT_GT(sensor0Fraction(45, 75), 0.995);  // both: sensor 0 (without the offset about half)
    EXPECT_LT(sensor0Fraction(85, 115), 0.02); // sensor 1 alone
}

TEST(PreviewMeshLayer, RejectsInconsistentUpdates) {
    ui::PreviewView view;
    SessionSnapshot s;
    MeshRowsUpdate u;
    u.rows = 2;
    u.cols = 3;
    u.rowStart = 0;
    u.rowCount = 2;
    u.positions.resize(5);  // should be 6
    u.valid.resize(6);
    u.gapIds.resize(6);
    s.meshes.push_back(u);
    EXPECT_THROW(view.applySnapshot(s), InvalidArgument);
}

}  // namespace
}  // namespace qs

namespace qs {
namespace {

// Live curvature recomputed for the changed rows only equals the curvature of the whole mesh
// (full resolution drawn: every knot is computed).
TEST(PreviewView, LiveCurvatureOfChangedRowsEqualsTheWholeMeshCurvature) {
    const auto snapshots = test::simulatedSnapshots(16);
    ui::PreviewView view;
    view.resize(640, 480);
    view.show();
    view.setKnotBudget(100000000);
    view.setLiveCurvature(true);
    for (const auto& s : snapshots) view.applySnapshot(*s);
    // Computed on the preview's worker thread: wait for the last rows.
    ASSERT_TRUE(test::waitUntil([&] { return !view.liveCurvaturePending(); }, 30000));
    const QuadGrid* grid = view.meshGrid(0);
    const std::vector<float>* live = view.liveMeanCurvature(0);
    ASSERT_TRUE(grid && live);
    ASSERT_EQ(live->size(), grid->knotCount());
    // The layer's window (meshCurvatureAuto, chosen from the first rows' noise).
    const CurvatureField full = meshCurvature(*grid, view.meshLayer(0)->liveCurvatureParams());
    std::size_t compared = 0;
    for (std::size_t i = 0; i < full.size(); ++i) {
        if (!full.valid[i]) {
            EXPECT_TRUE(std::isnan((*live)[i])) << i;
            continue;
        }
        ASSERT_NEAR((*live)[i], full.mean[i], 1e-6f) << "knot " << i;
        ++compared;
    }
    EXPECT_GT(compared, grid->knotCount() / 2);
    view.grabFrame().save(test::artefactDir() + "/preview_live_curvature.png");
}

// The knots a band draws at its stride: every stride-th row of the band's kChunkRows + 1 and its
// last one, in those rows every stride-th column and the last one (PreviewMeshLayer).
std::vector<std::uint8_t> drawnKnots(const ui::PreviewMeshLayer& layer) {
    const QuadGrid& g = layer.grid();
    std::vector<std::uint8_t> drawn(g.knotCount(), 0);
    for (int k = 0; k < layer.chunkCount(); ++k) {
        const int s = layer.chunkStride(k), first = k * ui::PreviewMeshLayer::kChunkRows;
        const int rows = std::min(ui::PreviewMeshLayer::kChunkRows + 1, g.rows() - first);
        if (s == 0 || rows <= 0) continue;
        std::vector<int> rs, cs;
        for (int r = 0; r < rows - 1; r += s) rs.push_back(first + r);
        rs.push_back(first + rows - 1);
        for (int c = 0; c < g.cols() - 1; c += s) cs.push_back(c);
        cs.push_back(g.cols() - 1);
        for (int r : rs)
            for (int c : cs) drawn[g.index(r, c)] = 1;
    }
    return drawn;
}

// With a coarse level of detail the worker computes only the drawn knots, and there the values
// equal the whole-mesh curvature (full-resolution neighbourhoods); refining the detail computes
// the new knots, again equal to the whole-mesh values.
TEST(PreviewView, LiveCurvatureAtTheDrawnKnotsEqualsTheWholeMeshCurvature) {
    const auto snapshots = test::simulatedSnapshots(16);
    ui::PreviewView view;
    view.resize(640, 480);
    view.show();
    ui::PreviewLodParams lod;
    lod.idleAfterMs = 600000;  // streaming detail throughout
    view.setLodParams(lod);
    view.setKnotBudget(1500);
    view.setColorMode(ui::PreviewColorMode::Gaussian);
    for (const auto& s : snapshots) {
        view.applySnapshot(*s);
        view.renderNow();
    }
    ASSERT_TRUE(test::waitUntil([&] { view.renderNow(); return !view.liveCurvaturePending(); }, 30000));
    view.renderNow();
    ASSERT_TRUE(test::waitUntil([&] { return !view.liveCurvaturePending(); }, 30000));
    EXPECT_EQ(view.liveCurvatureStats().lagRows, 0);
    const ui::PreviewMeshLayer* layer = view.meshLayer(0);
    ASSERT_NE(layer, nullptr);
    const QuadGrid& grid = layer->grid();
    const CurvatureField full = meshCurvature(grid, layer->liveCurvatureParams());
    const std::vector<float>& live = layer->liveGaussianCurvature();
    ASSERT_EQ(live.size(), grid.knotCount());
    auto compareDrawn = [&](const char* when) -> std::size_t {
        const std::vector<std::uint8_t> drawn = drawnKnots(*layer);
        std::size_t compared = 0, drawnCount = 0, wrong = 0;
        for (std::size_t i = 0; i < full.size(); ++i) {
            if (!drawn[i]) continue;
            ++drawnCount;
            const bool ok = full.valid[i] ? std::abs(live[i] - full.gaussian[i]) <= 1e-7f : std::isnan(live[i]);
            if (!ok && ++wrong <= 5)
                ADD_FAILURE() << when << " knot " << i << ": live " << live[i] << ", whole mesh "
                              << (full.valid[i] ? full.gaussian[i] : std::nanf(""));
            compared += full.valid[i] ? 1 : 0;
        }
        EXPECT_EQ(wrong, 0u) << when;
        EXPECT_GT(compared, drawnCount / 2) << when;
        return drawnCount;
    };
    int coarse = 0;
    for (int k = 0; k < layer->chunkCount(); ++k) coarse = std::max(coarse, layer->chunkStride(k));
    ASSERT_GE(coarse, 4) << "the budget should give a coarse level of detail";
    const std::size_t drawnCoarse = compareDrawn("coarse");
    // Far fewer knots were fitted than a whole-mesh computation per snapshot would.
    EXPECT_LT(layer->curvatureKnotsComputed(), grid.knotCount());
    EXPECT_LT(drawnCoarse * 8, grid.knotCount());

    // Full resolution: every knot is drawn, computed and equal to the whole-mesh value.
    view.setKnotBudget(100000000);
    ASSERT_TRUE(test::waitUntil([&] {
        view.renderNow();
        for (int k = 0; k < layer->chunkCount(); ++k)
            if (layer->chunkStride(k) != 1) return false;
        return !view.liveCurvaturePending();
    }, 30000));
    EXPECT_EQ(compareDrawn("refined"), grid.knotCount());
}

}  // namespace
}  // namespace qs

#include "core/mesh/FaceOrientation.h"
#include "ui/common/GridPolyData.h"

#include <vtkCellArray.h>
#include <vtkDataArray.h>
#include <vtkIdList.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkRenderer.h>
#include <vtkSmartPointer.h>

namespace qs {
namespace {

// Rows of a sphere cap (radius 50 mm, centre at the origin), 0.5 deg apart in both directions,
// with a hole of invalid knots.
MeshRowsUpdate sphereCapRows(int rows, int cols, int rowStart, int rowCount) {
    MeshRowsUpdate u;
    u.rows = rowStart + rowCount;
    u.cols = cols;
    u.rowStart = rowStart;
    u.rowCount = rowCount;
    const double deg = 3.14159265358979 / 180.0;
    for (int r = rowStart; r < rowStart + rowCount; ++r)
        for (int c = 0; c < cols; ++c) {
            const double a = (r - rows / 2) * 0.5 * deg, b = (c - cols / 2) * 0.5 * deg;
            const Eigen::Vector3d d(std::sin(b) * std::cos(a), std::sin(a), std::cos(a) * std::cos(b));
            u.positions.push_back((50.0 * d).cast<float>());
            const bool hole = r >= 40 && r < 44 && c >= 50 && c < 56;
            u.valid.push_back(hole ? 0 : 1);
            u.gapIds.push_back(-1);
        }
    return u;
}

// The preview shades smoothly: every drawn knot carries a unit normal, along the sphere's normal
// (central differences of the grid at the band's stride; one-sided at borders and holes), on the
// side of the band's quads (their winding), so lighting is continuous across cells and bands.
// Returns the quads checked.
std::size_t expectSphereNormals(vtkPolyData* poly, int stride, const char* what) {
    vtkDataArray* normals = poly->GetPointData()->GetNormals();
    if (!normals) {
        ADD_FAILURE() << what << ": no point normals";
        return 0;
    }
    EXPECT_EQ(normals->GetNumberOfTuples(), poly->GetNumberOfPoints()) << what;
    auto point = [&](vtkIdType i) {
        double p[3];
        poly->GetPoints()->GetPoint(i, p);
        return Eigen::Vector3d(p[0], p[1], p[2]);
    };
    auto normal = [&](vtkIdType i) {
        double n[3];
        normals->GetTuple(i, n);
        return Eigen::Vector3d(n[0], n[1], n[2]);
    };
    auto ids = vtkSmartPointer<vtkIdList>::New();
    vtkCellArray* polys = poly->GetPolys();
    std::size_t bad = 0;
    for (vtkIdType cell = 0; cell < polys->GetNumberOfCells(); ++cell) {
        polys->GetCellAtId(cell, ids);
        EXPECT_EQ(ids->GetNumberOfIds(), 4);
        if (ids->GetNumberOfIds() != 4) return 0;
        const Eigen::Vector3d p0 = point(ids->GetId(0));
        const Eigen::Vector3d face = (point(ids->GetId(1)) - p0).cross(point(ids->GetId(3)) - p0).normalized();
        for (int j = 0; j < 4; ++j) {
            const vtkIdType i = ids->GetId(j);
            const Eigen::Vector3d n = normal(i), p = point(i);
            // One-sided differences at a border or hole: within about half a grid step's angle.
            const bool ok = std::abs(n.norm() - 1.0) < 1e-5 &&
                            std::abs(n.dot(p.normalized())) > std::cos(stride * 0.5 * 3.14159265 / 180.0) && n.dot(face) > 0.99;
            if (!ok && ++bad <= 5)
                ADD_FAILURE() << what << " point " << i << ": normal (" << n.transpose() << "), sphere normal ("
                              << p.normalized().transpose() << "), quad normal (" << face.transpose() << ")";
        }
    }
    EXPECT_EQ(bad, 0u) << what;
    return std::size_t(polys->GetNumberOfCells());
}

TEST(PreviewMeshLayer, DrawnKnotsCarrySurfaceNormalsOnTheQuadsSide) {
    auto renderer = vtkSmartPointer<vtkRenderer>::New();
    const int rows = 150, cols = 120;
    for (int stride : {1, 4}) {
        ui::PreviewMeshLayer layer(renderer, 0, 0, 0);
        layer.setStride(stride);
        // Two updates: the first ends inside band 1, so band 1 is rebuilt with its later rows.
        layer.apply(sphereCapRows(rows, cols, 0, 100));
        layer.apply(sphereCapRows(rows, cols, 100, rows - 100));
        ASSERT_EQ(layer.chunkCount(), 3);
        std::size_t quads = 0;
        for (int k = 0; k < layer.chunkCount(); ++k) {
            ASSERT_EQ(layer.chunkStride(k), stride);
            quads += expectSphereNormals(layer.chunkPolyData(k), stride, "preview band");
        }
        EXPECT_GT(quads, stride == 1 ? 15000u : 900u);
    }
}

// The curvature view's poly data (fillPolyData) likewise, for both face windings.
TEST(GridPolyData, NormalsFollowTheSurfaceOnTheQuadsSide) {
    const MeshRowsUpdate u = sphereCapRows(90, 70, 0, 90);
    QuadGrid grid(90, 70);
    grid.positions() = u.positions;
    grid.validity() = u.valid;
    for (FaceWinding w : {FaceWinding::Forward, FaceWinding::Reversed}) {
        grid.setFaceWinding(w);
        auto poly = vtkSmartPointer<vtkPolyData>::New();
        ui::fillPolyData(grid, poly);
        EXPECT_GT(expectSphereNormals(poly, 1, w == FaceWinding::Forward ? "forward" : "reversed"), 5000u);
    }
}

}  // namespace
}  // namespace qs
