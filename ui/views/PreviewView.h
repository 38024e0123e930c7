#pragma once
/// \file PreviewView.h
/// The live preview: a VTK view of the session's meshes growing scanline by scanline, coloured
/// per pass x sensor, by live curvature (K or H, with a legend) or neutrally with only the gaps
/// standing out (a combo above the view chooses); gaps are filled in the signal colour
/// (PreviewColors.h) with an outline.
/// Performance (docs/gui.md): a snapshot re-uploads only the row bands it touched
/// (PreviewMeshLayer); the level of detail follows the view's pixel count (PreviewLod.h); renders
/// are coalesced to at most one every kFrameIntervalMs however fast snapshots arrive; live
/// curvature is computed by a worker thread (PreviewCurvatureWorker) for the changed rows only.
/// GUI thread only; the GUI thread never waits on the worker. VTK stays behind the pimpl.

#include "core/mesh/Gap.h"
#include "core/mesh/QuadGrid.h"
#include "core/session/SessionTypes.h"
#include "ui/common/CurvatureColorScale.h"
#include "ui/views/PreviewLod.h"
#include "ui/views/PreviewMeshLayer.h"

#include <Eigen/Core>
#include <QImage>
#include <QPointF>
#include <QWidget>

#include <cstddef>
#include <memory>
#include <utility>
#include <vector>

class QComboBox;

namespace qs::ui {

class PreviewView : public QWidget {
    Q_OBJECT
public:
    /// Minimum time between two renders (30 frames/s at most); snapshots in between coalesce.
    static constexpr int kFrameIntervalMs = 33;

    explicit PreviewView(QWidget* parent = nullptr);
    ~PreviewView() override;

    /// Applies the changed rows of every mesh in `snapshot` and schedules a render.
    /// Throws InvalidArgument for inconsistent updates (see PreviewMeshLayer::apply).
    void applySnapshot(const SessionSnapshot& snapshot);
    /// Removes every mesh (a new session starts); curvature results still out are dropped.
    void clear();

    /// Fits the camera to all meshes and follows the scan again until the user moves the camera.
    void resetCamera();
    /// Points the camera at gap `gapId` of mesh `meshId` (its rim bounding box, zoomed out 3x).
    /// Returns false when there is no such gap.
    bool focusGap(int meshId, int gapId);

    /// Renders now (normally renders are coalesced on a timer): updates the level of detail,
    /// rebuilds the bands that need it, renders.
    void renderNow();

    /// Colouring of the meshes (also chosen with the combo). Curvature modes start the worker
    /// and recompute every row once, then only the changed rows.
    void setColorMode(PreviewColorMode mode);
    PreviewColorMode colorMode() const;
    /// Legend range of K (1/mm^2) or H (1/mm); defaults [-0.004, 0.004] and [-0.05, 0.05].
    /// Throws InvalidArgument for another mode or an empty/non-finite range.
    void setCurvatureRange(PreviewColorMode quantity, double minValue, double maxValue);
    /// The colour scale of `quantity` (Gaussian or Mean), as the legend shows it.
    CurvatureColorScale colorScale(PreviewColorMode quantity) const;
    /// The legend: shown in the curvature modes, with the range of the current scale.
    bool legendVisible() const;
    std::pair<double, double> legendRange() const;
    /// The colour-mode combo above the 3D view (for tests driving the real widget).
    QComboBox* colorModeCombo() const;
    /// Compatibility: on = Mean with [-range, range], off = Pass.
    void setLiveCurvature(bool on, double rangePerMm = 0.05);
    bool liveCurvature() const;
    /// Live K / H of a mesh (PreviewMeshLayer); nullptr when unknown.
    const std::vector<float>* liveGaussianCurvature(int meshId) const;
    const std::vector<float>* liveMeanCurvature(int meshId) const;
    /// A curvature job is out or rows are stale (poll with a deadline after the last snapshot).
    bool liveCurvaturePending() const;
    /// Mesh rows the worker recomputed for mesh `meshId` so far (0 when unknown); only the rows
    /// the level of detail draws are computed (PreviewMeshLayer::takeCurvatureJob).
    std::size_t liveCurvatureRowsComputed(int meshId) const;
    struct LiveCurvatureStats {
        int lagRows = 0;              ///< max over meshes of PreviewMeshLayer::curvatureLagRows
        std::size_t knotsFitted = 0;  ///< by the worker since it started
        std::size_t rowsComputed = 0;
        double workerCpuMs = 0.0;     ///< the worker thread's CPU time
        double workerBusyMs = 0.0;    ///< its wall time spent on jobs
    };
    LiveCurvatureStats liveCurvatureStats() const;

    /// Knots drawn in total; 0 (the default) = the pixel rule of PreviewLod.h, otherwise this
    /// fixed budget both while streaming and when idle. Applies at the next render.
    void setKnotBudget(std::size_t knots);
    void setLodParams(const PreviewLodParams& params);
    /// true: renderNow() waits until the GPU finished the frame (frame-time measurements).
    void setSynchronousRendering(bool on);
    /// Renders and returns the frame buffer of the 3D view (device pixels).
    QImage grabFrame();
    /// Projects a world point (mm) to the view's frame-buffer pixel (origin top-left, as in
    /// grabFrame()). Uses the current camera.
    QPointF projectToPixel(const Eigen::Vector3d& pointMm) const;
    /// Size of the 3D view's frame buffer in pixels.
    QSize viewportSize() const;

    /// Meshes currently shown, and the mirror grid / gaps / layer of one (nullptr when unknown).
    std::vector<int> meshIds() const;
    const QuadGrid* meshGrid(int meshId) const;
    const std::vector<Gap>* meshGaps(int meshId) const;
    const PreviewMeshLayer* meshLayer(int meshId) const;

    struct FrameStats {
        std::size_t frames = 0;        ///< renders done
        double lastRenderMs = 0.0;     ///< duration of the last renderNow (LOD + rebuilds + render)
        double lastUpdateMs = 0.0;     ///< duration of the last applySnapshot
        int lastChunksRebuilt = 0;     ///< row bands rebuilt by the last applySnapshot
        int lastUploads = 0;           ///< row bands VTK re-uploaded in the last render
        std::size_t uploads = 0;       ///< row bands re-uploaded in all renders
        std::size_t drawnKnots = 0;    ///< knots drawn by the last render
        std::size_t knotBudget = 0;    ///< budget of the last render
        bool streaming = false;        ///< the last render used the streaming budget
        std::size_t snapshots = 0;     ///< snapshots applied
        int curvatureLagRows = 0;      ///< live-curvature lag (rows) after the last render
    };
    FrameStats frameStats() const;
    /// The last render used the idle level of detail and every mesh was drawn at it in full
    /// (what an operator sees once the scan stopped and the view settled).
    bool detailComplete() const;

signals:
    /// After each render, with its duration in ms.
    void frameRendered(double renderMs);
    void colorModeChanged(qs::ui::PreviewColorMode mode);

private:
    void requestRender();
    void onCurvatureRows(const CurvatureRows& rows);
    void scheduleCurvatureJobs();

    struct Impl;
    std::unique_ptr<Impl> m_impl;
};

}  // namespace qs::ui
