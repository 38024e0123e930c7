#pragma once
/// \file PreviewMeshLayer.h
/// One growing mesh (a pass x sensor) of the live preview: a mirror of the session's grid plus
/// one VTK actor per band of kChunkRows rows ("chunk"), so a snapshot re-uploads only the bands
/// whose rows changed (VTK re-uploads a poly data's whole buffers when it is modified), and a gap
/// overlay (fill in the signal colour + outline, full resolution). Each band is drawn at its own
/// level-of-detail stride (PreviewLod.h) from buffers that only ever grow, so streaming never
/// reallocates; bands whose stride differs from their target are rebuilt a few at a time by
/// refine(). Colours are direct RGB bytes (no lookup-table pass). Internal to PreviewView; VTK
/// types are forward-declared only.

#include "core/mesh/Gap.h"
#include "core/mesh/QuadGrid.h"
#include "core/session/SessionTypes.h"
#include "ui/common/CurvatureColorScale.h"
#include "ui/views/PreviewCurvatureWorker.h"

#include <cstddef>
#include <memory>
#include <optional>
#include <vector>

class vtkPolyData;
class vtkRenderer;

namespace qs::ui {

/// What the preview colours the meshes by.
enum class PreviewColorMode {
    Pass,      ///< one muted colour per pass x sensor (PreviewColors.h)
    Gaussian,  ///< live mesh-quadric Gaussian curvature K (1/mm^2)
    Mean,      ///< live mesh-quadric mean curvature H (1/mm)
    Gaps,      ///< neutral grey, so only the gap highlights stand out
};

/// Neutral mesh colour of PreviewColorMode::Gaps.
constexpr Rgb kGapsModeMeshColor{150, 150, 150};

class PreviewMeshLayer {
public:
    /// Rows of the grid per band (a band holds kChunkRows + 1 rows of points so the cells between
    /// two bands exist).
    static constexpr int kChunkRows = 64;

    /// Adds nothing to the renderer until the first rows arrive. `renderer` must outlive the layer.
    PreviewMeshLayer(vtkRenderer* renderer, int meshId, int pass, int sensor);
    ~PreviewMeshLayer();
    PreviewMeshLayer(const PreviewMeshLayer&) = delete;
    PreviewMeshLayer& operator=(const PreviewMeshLayer&) = delete;

    /// Reserves the mirror (and the live curvature arrays) for `rows` rows, so growing up to that
    /// never reallocates (memory is not touched here). Throws InvalidArgument for rows < 0.
    void reserveRows(int rows);
    /// Copies the update's rows into the mirror, rebuilds the bands they touch at their target
    /// stride (new bands: the streaming stride), the gap overlay when the gap report changed, and
    /// marks the rows' live curvature dirty. Throws InvalidArgument when the update's arrays do
    /// not match rowCount x cols or its column count differs from earlier updates.
    void apply(const MeshRowsUpdate& update);

    int meshId() const noexcept { return m_meshId; }
    const QuadGrid& grid() const noexcept { return m_grid; }
    const std::vector<Gap>& gaps() const noexcept { return m_gaps; }
    bool finished() const noexcept { return m_finished; }
    int pass() const noexcept { return m_pass; }
    int sensor() const noexcept { return m_sensor; }
    /// Bounds of the valid knots (xmin, xmax, ymin, ymax, zmin, zmax); false when there is none.
    bool bounds(double out[6]) const;

    /// Level of detail (PreviewLod.h). Bands are numbered 0 .. chunkCount() - 1.
    int chunkCount() const noexcept;
    /// Bounds of the valid knots of band k; false when it has none.
    bool chunkBounds(int k, double out[6]) const;
    /// The poly data band k is drawn from (points, quads, point normals, colours); null when
    /// k is out of range. For tests.
    vtkPolyData* chunkPolyData(int k) const;
    /// Knots of band k at full resolution (its rows x cols).
    std::size_t chunkKnots(int k) const;
    /// Stride band k is drawn with now (0 when not built yet).
    int chunkStride(int k) const;
    /// Sets the stride every band should have (1 .. kMaxPreviewStride, a power of two): the
    /// streaming stride for bands built by apply() from now on and for every band's target.
    void setStride(int stride);
    /// Sets the target stride of band k only (e.g. full resolution for a band in view).
    void setChunkTarget(int k, int stride);
    int streamingStride() const noexcept;
    /// Rebuilds every band whose colours are stale and at most `maxChunks` bands whose stride
    /// differs from their target; returns how many it rebuilt. 0: the layer is up to date.
    int refine(int maxChunks);
    /// Knots currently drawn by the bands.
    std::size_t drawnKnots() const;
    /// Every band is drawn at its target stride with current colours (refine() would do nothing).
    bool refined() const;

    /// Colouring. Curvature modes use `scale` and the live values (grey until computed).
    /// Rebuilds no band here: they are marked stale and refined.
    void setColorMode(PreviewColorMode mode, const CurvatureColorScale& scale);
    PreviewColorMode colorMode() const noexcept;
    /// Live curvature is computed only at the knots the bands draw at their target stride (every
    /// stride-th row of a band and its last row, in those rows every stride-th column and the
    /// last one), from the full-resolution neighbourhood, so the values there equal the
    /// whole-mesh meshCurvature (with liveCurvatureParams()). A row is stale when a changed row lies
    /// within the fit window's reach (radius x rowStride rows) or its band's target stride became finer than the stride it
    /// was computed at (coarser needs nothing: its knots are a subset).
    /// The stale drawn rows as one worker job (nearest the scan front first, at most
    /// kMaxJobKnots knots), or nullopt when nothing is stale, a job is still out or no curvature
    /// mode is on. Marks the job out until applyCurvature() or dropCurvatureJob().
    std::optional<CurvatureJob> takeCurvatureJob(std::uint64_t generation);
    static constexpr std::size_t kMaxJobKnots = 262144;  ///< about 0.1 s of fitting on one core
    /// The job taken last will not come back (the worker's queue was full): its rows stay stale.
    void dropCurvatureJob();
    /// Stores the worker's values and marks the bands holding those rows stale (their colours).
    void applyCurvature(const CurvatureRows& rows);
    /// A job is out or drawn rows are stale.
    bool curvaturePending() const;
    /// Rows behind the scan front whose drawn values are not current yet: mesh rows minus the
    /// lowest stale drawn row (0 when every drawn knot is current or no curvature mode is on).
    int curvatureLagRows() const;
    /// Target rows / knots recomputed by the worker for this layer so far (counted when applied).
    std::size_t curvatureRowsComputed() const noexcept;
    std::size_t curvatureKnotsComputed() const noexcept;
    /// The live curvature's fit window: the adjacent 5 x 5 knots until the mesh has 16 rows, then
    /// meshCurvatureAuto's window for the scan's noise (chosen once per mesh; the rows computed
    /// before are redone with it). Live values equal meshCurvature(grid(), liveCurvatureParams()).
    MeshCurvatureParams liveCurvatureParams() const;
    /// Per-knot live K and H (row-major; NaN where undefined, not computed yet or not drawn;
    /// empty until a curvature mode was first switched on).
    const std::vector<float>& liveGaussianCurvature() const noexcept;
    const std::vector<float>& liveMeanCurvature() const noexcept;

    /// Pushes this layer's surfaces (bands and gap fill) back in depth by sensor() x
    /// `unitsPerSensor` units of VTK's coincident-topology offset (1.6e-5 of the window depth
    /// range each; PreviewView sets it from the camera, see PreviewView::renderNow), so where two
    /// sensors measured the same surface sensor 0 is drawn, not an interleaving of their noise.
    /// A change re-uploads the layer's bands at the next render.
    void setDepthOffsetUnits(double unitsPerSensor);
    double depthOffsetUnits() const noexcept;

    /// Bands rebuilt by the last apply() (for tests and benchmarks).
    int lastChunksRebuilt() const noexcept { return m_lastChunksRebuilt; }
    /// Bands modified since markRendered(): the ones VTK re-uploads at the next render.
    int chunksToUpload() const noexcept;
    /// Called after a render: the modified bands have been uploaded.
    void markRendered() noexcept;

    struct Impl;

private:
    std::unique_ptr<Impl> m_impl;
    QuadGrid m_grid;
    std::vector<Gap> m_gaps;
    int m_meshId = 0;
    int m_pass = 0;
    int m_sensor = 0;
    bool m_finished = false;
    int m_lastChunksRebuilt = 0;
};

}  // namespace qs::ui
