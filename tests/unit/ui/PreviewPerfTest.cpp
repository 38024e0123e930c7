// The fast live preview: row bands re-uploaded only for the changed rows, the level of detail
// from the view's pixel count, and live curvature on the worker (the simulated sphere's K near
// 1/r^2, recomputed for the changed rows plus the window border only).
#include "UiTestSupport.h"

#include "core/analysis/MeshCurvature.h"
#include "core/common/Error.h"
#include "ui/common/CurvatureColorScale.h"
#include "ui/views/PreviewLod.h"
#include "ui/views/PreviewMeshLayer.h"
#include "ui/views/PreviewView.h"

#include <QComboBox>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>

namespace qs {
namespace {

using ui::PreviewMeshLayer;

int bandsSpanned(const MeshRowsUpdate& u) {
    const int first = std::max(0, (u.rowStart - 1) / PreviewMeshLayer::kChunkRows);
    const int last = (u.rowStart + u.rowCount - 1) / PreviewMeshLayer::kChunkRows;
    return last - first + 1;
}

TEST(PreviewPerf, OnlyTheBandsOfTheChangedRowsAreUploaded) {
    const auto snapshots = test::simulatedSnapshots(16);
    ui::PreviewView view;
    view.setKnotBudget(100000000);  // full resolution: no level-of-detail change
    view.resize(640, 480);
    view.show();
    ASSERT_TRUE(test::waitUntil([&] { return view.isVisible(); }, 5000));
    std::size_t uploads = 0, bandFrames = 0;
    for (const auto& s : snapshots) {
        view.applySnapshot(*s);
        view.renderNow();
        const auto st = view.frameStats();
        const int spanned = bandsSpanned(s->meshes[0]);
        EXPECT_EQ(st.lastChunksRebuilt, spanned) << "rows " << s->meshes[0].rowStart << "+" << s->meshes[0].rowCount;
        EXPECT_EQ(st.lastUploads, spanned) << "rows " << s->meshes[0].rowStart << "+" << s->meshes[0].rowCount;
        uploads += std::size_t(st.lastUploads);
        bandFrames += std::size_t(view.meshLayer(0)->chunkCount());
    }
    // A full rebuild per frame would upload every band every frame.
    EXPECT_LT(2 * uploads, bandFrames);
    // A frame without a snapshot uploads nothing.
    view.renderNow();
    EXPECT_EQ(view.frameStats().lastUploads, 0);
    const PreviewMeshLayer* layer = view.meshLayer(0);
    ASSERT_NE(layer, nullptr);
    for (int k = 0; k < layer->chunkCount(); ++k) EXPECT_EQ(layer->chunkStride(k), 1) << "band " << k;
    EXPECT_EQ(layer->drawnKnots(), layer->grid().knotCount() + std::size_t(layer->chunkCount() - 1) * std::size_t(layer->grid().cols()));
}

TEST(PreviewPerf, SnapshotsBetweenTwoFramesCoalesceIntoOneRender) {
    const auto snapshots = test::simulatedSnapshots(16);
    ui::PreviewView view;
    view.resize(640, 480);
    view.show();
    ASSERT_TRUE(test::waitUntil([&] { return view.isVisible(); }, 5000));
    view.renderNow();
    const std::size_t frames = view.frameStats().frames;
    // Snapshots arriving faster than frames: applying them renders nothing by itself...
    for (const auto& s : snapshots) view.applySnapshot(*s);
    EXPECT_EQ(view.frameStats().frames, frames);
    EXPECT_EQ(view.frameStats().snapshots, snapshots.size());
    // ...and the event loop then renders them all in one frame (the next one is at least
    // kFrameIntervalMs later, longer than one event-loop slice of waitUntil).
    ASSERT_TRUE(test::waitUntil([&] { return view.frameStats().frames > frames; }, 10000));
    EXPECT_EQ(view.frameStats().frames, frames + 1);
}

TEST(PreviewLodRule, BudgetFollowsThePixelCount) {
    // Idle: one knot per pixel; streaming: one per 8 x 8 pixels.
    EXPECT_EQ(ui::previewKnotBudget(1280, 1024, false), 1310720u);
    EXPECT_EQ(ui::previewKnotBudget(1280, 1024, true), 20480u);
    EXPECT_EQ(ui::previewKnotBudget(0, 1024, true), 1u);
    EXPECT_EQ(ui::previewStride(2000, 2000, 1310720), 2);   // 1001 x 1001 knots
    EXPECT_EQ(ui::previewStride(2000, 2000, 20480), 16);    // 126 x 126 knots
    EXPECT_EQ(ui::previewStride(100, 100, 20480), 1);
    EXPECT_EQ(ui::previewStride(100000, 100000, 10), ui::kMaxPreviewStride);
    EXPECT_EQ(ui::previewStrideForKnots(4000000, 1310720), 2);
    EXPECT_EQ(ui::previewStrideForKnots(4000000, 20480), 16);
    EXPECT_EQ(ui::previewStrideForKnots(1000, 1000), 1);
}

TEST(PreviewLodRule, StreamingIsCoarserThanIdleAndBothFollowTheViewport) {
    const auto snapshots = test::simulatedSnapshots(32);
    ui::PreviewView view;
    view.resize(640, 480);
    view.show();
    ASSERT_TRUE(test::waitUntil([&] { return view.isVisible(); }, 5000));
    ui::PreviewLodParams lod;
    lod.idleAfterMs = 60000;  // every render below is a streaming one
    view.setLodParams(lod);
    for (const auto& s : snapshots) {
        view.applySnapshot(*s);
        view.renderNow();
    }
    // A few more frames let the progressive refinement reach the final stride everywhere.
    for (int i = 0; i < 20; ++i) view.renderNow();
    const QSize vp = view.viewportSize();
    const PreviewMeshLayer* layer = view.meshLayer(0);
    ASSERT_NE(layer, nullptr);
    auto st = view.frameStats();
    // Finished, but a snapshot came less than idleAfterMs ago: still the streaming detail (the
    // frame of the last scanline does not pay for the idle refinement).
    ASSERT_TRUE(st.streaming);
    EXPECT_LE(st.drawnKnots, std::size_t(1.5 * double(st.knotBudget)));
    // Streaming stride of the finished mesh, from the streaming budget of this viewport.
    const std::size_t knots = layer->grid().knotCount();
    const int streamStride = ui::previewStrideForKnots(knots, ui::previewKnotBudget(vp.width(), vp.height(), true));
    EXPECT_EQ(layer->streamingStride(), streamStride);
    EXPECT_GT(streamStride, 1);
    // Idle: the bands in view (all of them after resetCamera) at the idle stride.
    lod.idleAfterMs = 0;
    view.setLodParams(lod);
    view.resetCamera();
    for (int i = 0; i < 20; ++i) view.renderNow();
    st = view.frameStats();
    EXPECT_EQ(st.knotBudget, ui::previewKnotBudget(vp.width(), vp.height(), false));
    std::size_t visible = 0;  // every band with knots is in view after resetCamera
    for (int k = 0; k < layer->chunkCount(); ++k) {
        double b[6];
        if (layer->chunkBounds(k, b)) visible += layer->chunkKnots(k);
    }
    const int idleStride = ui::previewStrideForKnots(visible, st.knotBudget);
    EXPECT_LT(idleStride, streamStride);
    for (int k = 0; k < layer->chunkCount(); ++k) {
        double b[6];
        if (layer->chunkBounds(k, b)) {
            EXPECT_EQ(layer->chunkStride(k), idleStride) << "band " << k;
        }
    }
    EXPECT_LE(st.drawnKnots, std::size_t(1.5 * double(st.knotBudget)));
    EXPECT_EQ(view.frameStats().lastUploads, 0);
    // Streaming again: the first frame coarsens every band at once (refining goes a few bands
    // per frame, coarsening is cheap and makes the frame cheaper).
    lod.idleAfterMs = 600000;
    view.setLodParams(lod);
    view.applySnapshot(*snapshots.back());
    view.renderNow();
    const auto again = view.frameStats();
    ASSERT_TRUE(again.streaming);
    for (int k = 0; k < layer->chunkCount(); ++k) EXPECT_EQ(layer->chunkStride(k), streamStride) << "band " << k;
    EXPECT_LE(again.drawnKnots, std::size_t(1.5 * double(again.knotBudget)));
    lod.idleAfterMs = 0;
    view.setLodParams(lod);
    // A smaller view gets a smaller budget.
    view.resize(320, 240);
    ASSERT_TRUE(test::waitUntil([&] { return view.viewportSize().width() <= 320; }, 5000));
    view.renderNow();
    EXPECT_LT(view.frameStats().knotBudget, st.knotBudget);
}

TEST(PreviewLiveCurvature, SphereKIsNearOneOverRSquaredAndOnlyChangedRowsAreRecomputed) {
    const auto snapshots = test::simulatedSnapshots(24);
    ui::PreviewView view;
    view.resize(800, 600);
    view.setKnotBudget(100000000);  // full resolution: every knot computed (the LOD case: PreviewViewTest)
    view.show();
    ASSERT_TRUE(test::waitUntil([&] { return view.isVisible(); }, 5000));
    // Through the real combo above the view.
    QComboBox* combo = view.colorModeCombo();
    ASSERT_NE(combo, nullptr);
    combo->setCurrentIndex(combo->findData(int(ui::PreviewColorMode::Gaussian)));
    ASSERT_EQ(view.colorMode(), ui::PreviewColorMode::Gaussian);
    EXPECT_TRUE(view.legendVisible());

    std::size_t computed = 0, wholeMesh = 0;
    for (const auto& s : snapshots) {
        view.applySnapshot(*s);
        ASSERT_TRUE(test::waitUntil([&] { return !view.liveCurvaturePending(); }, 20000));
        const MeshRowsUpdate& u = s->meshes[0];
        // The changed rows and the rows whose fit window reaches them (radius x rowStride rows).
        const MeshCurvatureParams live = view.meshLayer(0)->liveCurvatureParams();
        const int reach = live.radius * live.rowStride;
        const std::size_t expected = std::size_t(u.rows - std::max(0, u.rowStart - reach));
        EXPECT_EQ(view.liveCurvatureRowsComputed(0) - computed, expected) << "rows " << u.rowStart << "+" << u.rowCount;
        computed = view.liveCurvatureRowsComputed(0);
        wholeMesh += std::size_t(u.rows);
    }
    EXPECT_LT(computed * 3, wholeMesh);

    // Per-knot K on the upper cap of the sphere (centre (0, 0, 25) mm, r = 25 mm): 1/r^2.
    const double kRef = 1.0 / (25.0 * 25.0);
    const QuadGrid* grid = view.meshGrid(0);
    const std::vector<float>* k = view.liveGaussianCurvature(0);
    ASSERT_TRUE(grid && k);
    ASSERT_EQ(k->size(), grid->knotCount());
    std::vector<double> cap;
    for (std::size_t i = 0; i < grid->knotCount(); ++i) {
        const Eigen::Vector3f p = grid->positions()[i];
        if (!grid->validity()[i] || p.z() < 40.0f || std::isnan((*k)[i])) continue;
        cap.push_back((*k)[i]);
    }
    ASSERT_GT(cap.size(), 200u);
    // The mesh-quadric K of the simulated scan (0.01 mm noise) over the layer's automatic window
    // (meshCurvatureAuto): quartiles 0.96 / 1.01 / 1.05 x 1/r^2. With the 5 x 5 adjacent knots
    // (about 0.4 mm apart) they were 0.45 / 0.88 / 1.36 (median 12 % low, and 30 % low at the top).
    // The live values equal the whole-mesh ones (PreviewViewTest).
    std::sort(cap.begin(), cap.end());
    const double median = cap[cap.size() / 2];
    std::cout << "cap K quartiles " << cap[cap.size() / 4] << " " << median << " " << cap[3 * cap.size() / 4]
              << " (1/r^2 = " << kRef << ", " << cap.size() << " knots)\n";
    EXPECT_NEAR(median, kRef, 0.05 * kRef);
    EXPECT_GT(cap[cap.size() / 4], 0.85 * kRef);
    EXPECT_LT(cap[3 * cap.size() / 4], 1.15 * kRef);

    // The legend's range holds 1/r^2, and the rendered pixels around the top of the sphere map
    // back through the legend's colour scale to the K of the knots there (median over a pixel
    // patch covering about 10 x 10 mm of the surface, some 1000 knots), and so to about 1/r^2.
    view.resetCamera();
    const auto legend = view.legendRange();
    const ui::CurvatureColorScale scale = view.colorScale(ui::PreviewColorMode::Gaussian);
    EXPECT_DOUBLE_EQ(legend.first, scale.minValue());
    EXPECT_DOUBLE_EQ(legend.second, scale.maxValue());
    EXPECT_LT(legend.first, kRef);
    EXPECT_GT(legend.second, kRef);
    const QImage frame = view.grabFrame();
    frame.save(test::artefactDir() + "/preview_live_gaussian.png");
    int sampled = 0;
    for (const Eigen::Vector3d& top : {Eigen::Vector3d(0, 0, 50), Eigen::Vector3d(5, 5, 25 + std::sqrt(575.0))}) {
        const QPoint px = view.projectToPixel(top).toPoint();
        ASSERT_TRUE(frame.rect().contains(px));
        const QPointF side = view.projectToPixel(top + Eigen::Vector3d(5.0, 0, 0));
        const int half = std::max(4, int(std::lround(std::hypot(side.x() - px.x(), side.y() - px.y()))));
        std::vector<double> values;
        for (int dy = -half; dy <= half; ++dy)
            for (int dx = -half; dx <= half; ++dx) {
                const QColor c = frame.pixelColor(px + QPoint(dx, dy));
                if (const auto v = scale.valueOf(c.red(), c.green(), c.blue())) values.push_back(*v);
            }
        ASSERT_GT(values.size(), 60u) << "pixel " << px.x() << "," << px.y() << " is " << frame.pixelColor(px).name().toStdString();
        std::sort(values.begin(), values.end());
        // The knots' own K in the same 10 x 10 mm.
        std::vector<double> knots;
        for (std::size_t i = 0; i < grid->knotCount(); ++i) {
            const Eigen::Vector3f p = grid->positions()[i];
            if (grid->validity()[i] && !std::isnan((*k)[i]) && p.z() > 40.0f && std::fabs(p.x() - top.x()) < 5.0 &&
                std::fabs(p.y() - top.y()) < 5.0)
                knots.push_back((*k)[i]);
        }
        ASSERT_GT(knots.size(), 300u);
        std::nth_element(knots.begin(), knots.begin() + knots.size() / 2, knots.end());
        EXPECT_NEAR(values[values.size() / 2], knots[knots.size() / 2], 0.1 * kRef) << "around pixel " << px.x() << "," << px.y();
        EXPECT_NEAR(values[values.size() / 2], kRef, 0.1 * kRef) << "around pixel " << px.x() << "," << px.y();
        ++sampled;
    }
    EXPECT_EQ(sampled, 2);

    // Back to the pass colour: no legend, no more curvature jobs.
    view.setColorMode(ui::PreviewColorMode::Pass);
    EXPECT_FALSE(view.legendVisible());
    EXPECT_EQ(combo->currentData().toInt(), int(ui::PreviewColorMode::Pass));
    EXPECT_FALSE(view.liveCurvaturePending());
}

TEST(PreviewLiveCurvature, ColorScaleMapsBackAndRejectsBadRanges) {
    const ui::CurvatureColorScale s(-0.004, 0.004);
    for (double v : {-0.004, -0.0021, 0.0, 0.0016, 0.004}) {
        const ui::Rgb c = s.color(v);
        const auto back = s.valueOf(c[0], c[1], c[2]);
        ASSERT_TRUE(back.has_value()) << v;
        EXPECT_NEAR(*back, v, 2.0 * s.resolution()) << v;
        // A lit pixel: the colour times a light factor keeps its value.
        const auto lit = s.valueOf(int(0.6 * c[0]), int(0.6 * c[1]), int(0.6 * c[2]));
        ASSERT_TRUE(lit.has_value()) << v;
        EXPECT_NEAR(*lit, v, 6.0 * s.resolution()) << v;
    }
    EXPECT_EQ(s.color(std::nan("")), ui::kUndefinedCurvatureColor);
    EXPECT_FALSE(s.valueOf(128, 128, 128).has_value());
    EXPECT_FALSE(s.valueOf(ui::kBackgroundColor[0], ui::kBackgroundColor[1], ui::kBackgroundColor[2]).has_value());
    EXPECT_THROW(ui::CurvatureColorScale(0.01, 0.01), InvalidArgument);
    EXPECT_THROW(ui::CurvatureColorScale(0.0, std::nan("")), InvalidArgument);
    ui::PreviewView view;
    EXPECT_THROW(view.setCurvatureRange(ui::PreviewColorMode::Pass, -1, 1), InvalidArgument);
    EXPECT_THROW(view.setCurvatureRange(ui::PreviewColorMode::Mean, 1, -1), InvalidArgument);
}

}  // namespace
}  // namespace qs
