#include "ui/views/PreviewMeshLayer.h"

#include "core/analysis/MeshCurvature.h"
#include "core/common/Error.h"
#include "ui/common/GridNormals.h"
#include "ui/common/PreviewColors.h"
#include "ui/views/PreviewGapOverlay.h"
#include "ui/views/PreviewLod.h"

#include <vtkActor.h>
#include <vtkCellArray.h>
#include <vtkFloatArray.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkProperty.h>
#include <vtkRenderer.h>
#include <vtkSmartPointer.h>
#include <vtkTypeInt32Array.h>
#include <vtkUnsignedCharArray.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <utility>

namespace qs::ui {
namespace {

void setColor(vtkProperty* p, const Rgb& c) { p->SetColor(c[0] / 255.0, c[1] / 255.0, c[2] / 255.0); }

// Unlit: a rendered pixel has exactly the signal colour (tests check it).
void makeFlat(vtkProperty* p, const Rgb& c) {
    setColor(p, c);
    p->SetAmbient(1.0);
    p->SetDiffuse(0.0);
    p->SetSpecular(0.0);
}

// Grows `v` to at least n elements (never shrinks: a band's buffers are allocated once per
// stride it is drawn with and reused by every later rebuild).
template <typename T>
T* ensure(std::vector<T>& v, std::size_t n) {
    if (v.size() < n) v.resize(n);
    return v.data();
}

bool isCurvatureMode(PreviewColorMode m) { return m == PreviewColorMode::Gaussian || m == PreviewColorMode::Mean; }

// A band of kChunkRows rows. The buffers come first so that they outlive the VTK arrays that
// point into them (SetArray with save = 1: VTK never frees them).
struct Chunk {
    std::vector<float> xyzBuf;
    std::vector<float> normalBuf;
    std::vector<std::uint8_t> rgbBuf;
    std::vector<vtkTypeInt32> connBuf, offsetBuf;
    vtkSmartPointer<vtkFloatArray> xyz, normals;
    vtkSmartPointer<vtkUnsignedCharArray> rgb;
    vtkSmartPointer<vtkTypeInt32Array> offsets, conn;
    vtkSmartPointer<vtkCellArray> cells;
    vtkSmartPointer<vtkPolyData> poly;
    vtkSmartPointer<vtkActor> actor;
    int stride = 0;       // drawn with (0: not built)
    int target = 1;       // wanted
    bool stale = false;   // colours (or geometry) out of date
    bool modified = false;  // modified since the last render: VTK re-uploads it
    std::size_t drawn = 0;
    double bounds[6] = {0, -1, 0, -1, 0, -1};
};

}  // namespace

struct PreviewMeshLayer::Impl {
    vtkRenderer* renderer = nullptr;
    Rgb color{};
    double depthUnits = 0.0;  // depth offset of this layer's surfaces (setDepthOffsetUnits)
    std::vector<std::unique_ptr<Chunk>> chunks;
    vtkSmartPointer<vtkPolyData> gapFill, gapOutline;
    vtkSmartPointer<vtkActor> gapFillActor, gapOutlineActor;
    int reservedRows = 0;
    bool haveReference = false;
    Eigen::Vector3f reference = Eigen::Vector3f::Zero();  // stand-in position of invalid knots
    double bounds[6] = {0, -1, 0, -1, 0, -1};
    std::vector<int> sampleRows, sampleCols;
    std::vector<std::uint8_t> bandValid;
    int stride = 1;  // streaming stride: new bands and every band's target
    PreviewColorMode mode = PreviewColorMode::Pass;
    CurvatureColorScale scale{-0.05, 0.05};
    // Live curvature, per knot (NaN: undefined or not computed yet). Computed only at the knots
    // the bands draw at their target stride (see neededRows).
    std::vector<float> gaussian, mean;
    std::vector<std::uint8_t> curvHave;    // per row: column stride its values are current at (0: stale)
    std::vector<std::uint32_t> curvEpoch;  // per row: epoch of the last change that made it stale
    std::vector<std::uint8_t> needBuf;
    bool jobOut = false;
    std::size_t rowsComputed = 0, knotsComputed = 0;
    // The fit window (meshCurvatureAuto: from the scan's noise), chosen once the mesh has
    // kRowsToChooseWindow rows; until then the adjacent knots (windowChosen false).
    MeshCurvatureParams curvParams;
    bool windowChosen = false;
    static constexpr int kRowsToChooseWindow = 16;
    int curvatureReach() const { return curvParams.radius * curvParams.rowStride; }

    void growRows(int rows) {
        curvHave.resize(std::size_t(rows), 0);
        curvEpoch.resize(std::size_t(rows), 0);
    }
    void markCurvatureStale(int lo, int hi) {
        // Epochs are unique over all layers (GUI thread only), so a late result for a replaced
        // mesh with the same id never matches a row of the new one.
        static std::uint32_t lastEpoch = 0;
        const std::uint32_t epoch = ++lastEpoch;
        for (int r = std::max(0, lo); r <= hi && r < int(curvHave.size()); ++r) {
            curvHave[std::size_t(r)] = 0;
            curvEpoch[std::size_t(r)] = epoch;
        }
    }
    // need[r]: the finest target stride of the bands that draw row r (0: no band draws it). A band
    // draws every stride-th row of its kChunkRows + 1 and its last one (rebuildChunk).
    const std::vector<std::uint8_t>& neededRows(int gridRows) {
        needBuf.assign(std::size_t(std::max(0, gridRows)), 0);
        auto need = [&](int r, int t) {
            std::uint8_t& n = needBuf[std::size_t(r)];
            n = n == 0 ? std::uint8_t(t) : std::min(n, std::uint8_t(t));
        };
        for (std::size_t k = 0; k < chunks.size(); ++k) {
            const int first = int(k) * kChunkRows, rows = std::min(kChunkRows + 1, gridRows - first);
            if (rows <= 0) break;
            const int t = chunks[k]->target;
            for (int r = 0; r < rows - 1; r += t) need(first + r, t);
            need(first + rows - 1, t);
        }
        return needBuf;
    }
    bool rowStale(std::size_t r, std::uint8_t need) const { return need != 0 && (curvHave[r] == 0 || curvHave[r] > need); }

    Chunk& chunk(std::size_t k) {
        while (chunks.size() <= k) {
            auto c = std::make_unique<Chunk>();
            c->poly = vtkSmartPointer<vtkPolyData>::New();
            c->xyz = vtkSmartPointer<vtkFloatArray>::New();
            c->xyz->SetNumberOfComponents(3);
            auto points = vtkSmartPointer<vtkPoints>::New();
            points->SetData(c->xyz);
            c->poly->SetPoints(points);
            c->normals = vtkSmartPointer<vtkFloatArray>::New();
            c->normals->SetNumberOfComponents(3);
            c->normals->SetName("Normals");
            c->rgb = vtkSmartPointer<vtkUnsignedCharArray>::New();
            c->rgb->SetNumberOfComponents(3);
            c->rgb->SetName("colors");
            c->offsets = vtkSmartPointer<vtkTypeInt32Array>::New();
            c->conn = vtkSmartPointer<vtkTypeInt32Array>::New();
            c->cells = vtkSmartPointer<vtkCellArray>::New();
            c->poly->SetPolys(c->cells);
            auto mapper = vtkSmartPointer<vtkPolyDataMapper>::New();
            mapper->SetInputData(c->poly);
            mapper->ScalarVisibilityOff();
            // Direct RGB bytes: no lookup-table pass over the scalars.
            mapper->SetColorModeToDirectScalars();
            mapper->SetScalarModeToUsePointData();
            mapper->SetRelativeCoincidentTopologyPolygonOffsetParameters(0.0, depthUnits);
            c->actor = vtkSmartPointer<vtkActor>::New();
            c->actor->SetMapper(mapper);
            c->target = stride;
            applyMode(*c);
            renderer->AddActor(c->actor);
            chunks.push_back(std::move(c));
        }
        return *chunks[k];
    }

    void applyMode(Chunk& c) const {
        vtkProperty* p = c.actor->GetProperty();
        if (isCurvatureMode(mode)) {
            // No specular: a lit pixel keeps the hue of its colour (CurvatureColorScale::valueOf).
            p->SetColor(1.0, 1.0, 1.0);
            p->SetSpecular(0.0);
        } else {
            setColor(p, mode == PreviewColorMode::Gaps ? kGapsModeMeshColor : color);
            p->SetSpecular(0.15);
        }
    }

    static void chunkRange(int lo, int hi, int& first, int& last) {
        // Row r is in band r / R and, as the shared last row, in band r / R - 1.
        first = std::max(0, (lo - 1) / kChunkRows);
        last = hi / kChunkRows;
    }

    void rebuildChunk(const QuadGrid& grid, int k, int chunkStride);
    void rebuildGaps(const QuadGrid& grid, const std::vector<Gap>& gaps);
};

// Level of detail: every `stride`-th row and column of the band (plus its last ones). A coarse
// cell is drawn only when every knot it covers is valid, so it never hides a gap.
void PreviewMeshLayer::Impl::rebuildChunk(const QuadGrid& grid, int k, int chunkStride) {
    Chunk& c = chunk(std::size_t(k));
    const int first = k * kChunkRows;
    const int rows = std::min(kChunkRows + 1, grid.rows() - first);
    const int cols = grid.cols();
    if (rows <= 0) return;
    sampleRows.clear();
    for (int r = 0; r < rows - 1; r += chunkStride) sampleRows.push_back(r);
    sampleRows.push_back(rows - 1);
    sampleCols.clear();
    for (int col = 0; col < cols - 1; col += chunkStride) sampleCols.push_back(col);
    sampleCols.push_back(cols - 1);
    const int sr = int(sampleRows.size()), sc = int(sampleCols.size());
    // Capacity for a full band at this stride: the growing last band never reallocates.
    const std::size_t fullRows = std::size_t(kChunkRows / chunkStride + 2);
    const std::size_t capPoints = std::max(fullRows, std::size_t(sr)) * std::size_t(sc);
    const std::size_t capCells = capPoints;
    float* xyz = ensure(c.xyzBuf, 3 * capPoints);
    const auto& pos = grid.positions();
    const auto& valid = grid.validity();
    std::size_t out = 0;
    for (int r : sampleRows) {
        const std::size_t rowBase = grid.index(first + r, 0);
        for (int col : sampleCols) {
            const std::size_t i = rowBase + std::size_t(col);
            const Eigen::Vector3f& p = valid[i] ? pos[i] : reference;
            xyz[out++] = p.x();
            xyz[out++] = p.y();
            xyz[out++] = p.z();
        }
    }
    const vtkIdType nPoints = vtkIdType(sr) * sc;
    c.xyz->SetArray(xyz, 3 * nPoints, 1);
    float* nrm = ensure(c.normalBuf, 3 * capPoints);
    // Smooth shading (without normals VTK shades each quad flat and the cells' measurement noise
    // shows as a patchwork); the band's quads are Forward-wound.
    fillGridNormals(grid, first, sampleRows, sampleCols, chunkStride, FaceWinding::Forward, nrm);
    c.normals->SetArray(nrm, 3 * nPoints, 1);
    c.poly->GetPointData()->SetNormals(c.normals);
    vtkTypeInt32* conn = ensure(c.connBuf, 4 * capCells);
    std::size_t nConn = 0;
    bandValid.resize(std::size_t(cols));
    for (int br = 0; br + 1 < sr; ++br) {
        // bandValid[col]: knots (r0..r1, col) all valid.
        const int r0 = sampleRows[std::size_t(br)], r1 = sampleRows[std::size_t(br) + 1];
        std::fill(bandValid.begin(), bandValid.end(), std::uint8_t(1));
        for (int r = r0; r <= r1; ++r) {
            const std::uint8_t* v = &valid[grid.index(first + r, 0)];
            for (int col = 0; col < cols; ++col) bandValid[std::size_t(col)] &= v[col];
        }
        for (int bc = 0; bc + 1 < sc; ++bc) {
            const int c0 = sampleCols[std::size_t(bc)], c1 = sampleCols[std::size_t(bc) + 1];
            bool ok = true;
            for (int col = c0; col <= c1 && ok; ++col) ok = bandValid[std::size_t(col)] != 0;
            if (!ok) continue;
            const vtkTypeInt32 i0 = vtkTypeInt32(br * sc + bc);
            conn[nConn++] = i0;
            conn[nConn++] = i0 + 1;
            conn[nConn++] = i0 + 1 + sc;
            conn[nConn++] = i0 + sc;
        }
    }
    const std::size_t nCells = nConn / 4;
    if (c.offsetBuf.size() < capCells + 1) {
        ensure(c.offsetBuf, capCells + 1);
        for (std::size_t i = 0; i < c.offsetBuf.size(); ++i) c.offsetBuf[i] = vtkTypeInt32(4 * i);
    }
    c.offsets->SetArray(c.offsetBuf.data(), vtkIdType(nCells + 1), 1);
    c.conn->SetArray(conn, vtkIdType(nConn), 1);
    c.cells->SetData(c.offsets, c.conn);

    auto* mapper = vtkPolyDataMapper::SafeDownCast(c.actor->GetMapper());
    const std::vector<float>& values = mode == PreviewColorMode::Gaussian ? gaussian : mean;
    if (isCurvatureMode(mode)) {
        std::uint8_t* rgb = ensure(c.rgbBuf, 3 * capPoints);
        const bool have = values.size() == grid.knotCount();
        std::size_t o = 0;
        for (int r : sampleRows)
            for (int col : sampleCols) {
                const Rgb v = scale.color(have ? double(values[grid.index(first + r, col)]) : std::nan(""));
                rgb[o++] = v[0];
                rgb[o++] = v[1];
                rgb[o++] = v[2];
            }
        c.rgb->SetArray(rgb, 3 * nPoints, 1);
        c.poly->GetPointData()->SetScalars(c.rgb);
        mapper->ScalarVisibilityOn();
    } else {
        c.poly->GetPointData()->SetScalars(nullptr);
        mapper->ScalarVisibilityOff();
    }
    applyMode(c);
    c.xyz->Modified();
    c.normals->Modified();
    c.poly->GetPoints()->Modified();
    c.cells->Modified();
    c.poly->Modified();
    c.stride = chunkStride;
    c.stale = false;
    c.modified = true;
    c.drawn = std::size_t(nPoints);
}

PreviewMeshLayer::PreviewMeshLayer(vtkRenderer* renderer, int meshId, int pass, int sensor)
    : m_impl(std::make_unique<Impl>()), m_meshId(meshId), m_pass(pass), m_sensor(sensor) {
    if (!renderer) throw InvalidArgument("PreviewMeshLayer: renderer is null");
    m_impl->renderer = renderer;
    m_impl->color = passColor(pass, sensor);
    auto makeOverlay = [&](vtkSmartPointer<vtkPolyData>& poly, vtkSmartPointer<vtkActor>& actor,
                           const Rgb& c, bool lines) {
        poly = vtkSmartPointer<vtkPolyData>::New();
        auto points = vtkSmartPointer<vtkPoints>::New();
        poly->SetPoints(points);
        auto mapper = vtkSmartPointer<vtkPolyDataMapper>::New();
        mapper->SetInputData(poly);
        mapper->ScalarVisibilityOff();
        // Outline lines lie on mesh edges: pull them towards the camera.
        if (lines) mapper->SetRelativeCoincidentTopologyLineOffsetParameters(-2.0, -6.0);
        else mapper->SetRelativeCoincidentTopologyPolygonOffsetParameters(0.0, m_impl->depthUnits);
        actor = vtkSmartPointer<vtkActor>::New();
        actor->SetMapper(mapper);
        makeFlat(actor->GetProperty(), c);
        if (lines) actor->GetProperty()->SetLineWidth(3.0f);
        renderer->AddActor(actor);
    };
    makeOverlay(m_impl->gapFill, m_impl->gapFillActor, kGapColor, false);
    makeOverlay(m_impl->gapOutline, m_impl->gapOutlineActor, kGapOutlineColor, true);
}

PreviewMeshLayer::~PreviewMeshLayer() {
    for (auto& c : m_impl->chunks) m_impl->renderer->RemoveActor(c->actor);
    m_impl->renderer->RemoveActor(m_impl->gapFillActor);
    m_impl->renderer->RemoveActor(m_impl->gapOutlineActor);
}

void PreviewMeshLayer::reserveRows(int rows) {
    if (rows < 0) throw InvalidArgument("preview: mesh " + std::to_string(m_meshId) + " cannot reserve " + std::to_string(rows) + " rows");
    Impl& d = *m_impl;
    if (rows <= d.reservedRows) return;
    d.reservedRows = rows;
    if (m_grid.cols() > 0) {
        m_grid.reserveRows(rows, false);
        if (!d.mean.empty()) {
            d.mean.reserve(std::size_t(rows) * std::size_t(m_grid.cols()));
            d.gaussian.reserve(d.mean.capacity());
        }
    }
}

void PreviewMeshLayer::apply(const MeshRowsUpdate& u) {
    const std::size_t expected = std::size_t(std::max(u.rowCount, 0)) * std::size_t(std::max(u.cols, 0));
    if (u.rowCount < 0 || u.rowStart < 0 || u.cols <= 0 || u.rowStart + u.rowCount > u.rows ||
        u.positions.size() != expected || u.valid.size() != expected || u.gapIds.size() != expected)
        throw InvalidArgument("preview: mesh " + std::to_string(u.meshId) + " update has " +
                              std::to_string(u.positions.size()) + " knots for rows " +
                              std::to_string(u.rowStart) + "+" + std::to_string(u.rowCount) + " x " +
                              std::to_string(u.cols) + " columns");
    Impl& d = *m_impl;
    if (m_grid.cols() == 0 && m_grid.rows() == 0) {
        m_grid = QuadGrid(0, u.cols);
        if (d.reservedRows > 0) m_grid.reserveRows(d.reservedRows, false);
    }
    if (m_grid.cols() != u.cols)
        throw InvalidArgument("preview: mesh " + std::to_string(u.meshId) + " changed from " +
                              std::to_string(m_grid.cols()) + " to " + std::to_string(u.cols) + " columns");
    if (u.rows > m_grid.rows()) {
        // Without a reservation (reserveRows), amortised doubling; the memory is not pre-touched
        // (that would cost a pass over the whole reservation on the GUI thread).
        if (u.rows > d.reservedRows) {
            d.reservedRows = std::max({u.rows, 2 * d.reservedRows, 8 * kChunkRows});
            m_grid.reserveRows(d.reservedRows, false);
        }
        m_grid.resizeRows(u.rows);
        d.growRows(u.rows);
        if (!d.mean.empty() || isCurvatureMode(d.mode)) {
            d.mean.resize(m_grid.knotCount(), std::numeric_limits<float>::quiet_NaN());
            d.gaussian.resize(m_grid.knotCount(), std::numeric_limits<float>::quiet_NaN());
        }
    }
    if (u.rowCount > 0) {
        int firstChunk = 0, lastChunk = 0;
        Impl::chunkRange(u.rowStart, u.rowStart + u.rowCount - 1, firstChunk, lastChunk);
        d.chunk(std::size_t(lastChunk));
    }
    const std::size_t base = m_grid.index(u.rowStart, 0);
    std::copy(u.positions.begin(), u.positions.end(), m_grid.positions().begin() + std::ptrdiff_t(base));
    std::copy(u.valid.begin(), u.valid.end(), m_grid.validity().begin() + std::ptrdiff_t(base));
    std::copy(u.gapIds.begin(), u.gapIds.end(), m_grid.gapIds().begin() + std::ptrdiff_t(base));
    for (int r = 0; r < u.rowCount; ++r) {
        const int row = u.rowStart + r;
        Chunk* owners[2] = {&d.chunk(std::size_t(row / kChunkRows)),
                            row % kChunkRows == 0 && row > 0 ? &d.chunk(std::size_t(row / kChunkRows - 1)) : nullptr};
        for (int c = 0; c < u.cols; ++c) {
            const std::size_t i = std::size_t(r) * std::size_t(u.cols) + std::size_t(c);
            if (!u.valid[i]) continue;
            const Eigen::Vector3f& p = u.positions[i];
            if (!d.haveReference) {
                d.haveReference = true;
                d.reference = p;
                for (int a = 0; a < 3; ++a) d.bounds[2 * a] = d.bounds[2 * a + 1] = p[a];
            }
            for (Chunk* ch : owners) {
                if (!ch) continue;
                if (ch->bounds[0] > ch->bounds[1])
                    for (int a = 0; a < 3; ++a) ch->bounds[2 * a] = ch->bounds[2 * a + 1] = p[a];
                for (int a = 0; a < 3; ++a) {
                    ch->bounds[2 * a] = std::min(ch->bounds[2 * a], double(p[a]));
                    ch->bounds[2 * a + 1] = std::max(ch->bounds[2 * a + 1], double(p[a]));
                }
            }
        }
    }
    for (const auto& ch : d.chunks)
        if (ch->bounds[0] <= ch->bounds[1])
            for (int a = 0; a < 3; ++a) {
                d.bounds[2 * a] = std::min(d.bounds[2 * a], ch->bounds[2 * a]);
                d.bounds[2 * a + 1] = std::max(d.bounds[2 * a + 1], ch->bounds[2 * a + 1]);
            }
    m_lastChunksRebuilt = 0;
    if (u.rowCount > 0 && d.haveReference) {
        const int lo = u.rowStart, hi = u.rowStart + u.rowCount - 1;
        int firstChunk = 0, lastChunk = 0;
        Impl::chunkRange(lo, hi, firstChunk, lastChunk);
        for (int k = firstChunk; k <= lastChunk; ++k) {
            d.rebuildChunk(m_grid, k, d.chunk(std::size_t(k)).target);
            ++m_lastChunksRebuilt;
        }
        // Values change where the fit window reaches a changed row.
        const int reach = d.curvatureReach();
        d.markCurvatureStale(lo - reach, std::min(m_grid.rows() - 1, hi + reach));
    }
    m_finished = u.finished;
    if (u.gaps.size() != m_gaps.size() || u.finished) {
        m_gaps = u.gaps;
        d.rebuildGaps(m_grid, m_gaps);
    }
}

bool PreviewMeshLayer::bounds(double out[6]) const {
    if (m_impl->bounds[0] > m_impl->bounds[1]) return false;
    std::copy(m_impl->bounds, m_impl->bounds + 6, out);
    return true;
}

int PreviewMeshLayer::chunkCount() const noexcept { return int(m_impl->chunks.size()); }

bool PreviewMeshLayer::chunkBounds(int k, double out[6]) const {
    if (k < 0 || k >= chunkCount()) return false;
    const Chunk& c = *m_impl->chunks[std::size_t(k)];
    if (c.bounds[0] > c.bounds[1]) return false;
    std::copy(c.bounds, c.bounds + 6, out);
    return true;
}

vtkPolyData* PreviewMeshLayer::chunkPolyData(int k) const {
    return k < 0 || k >= chunkCount() ? nullptr : m_impl->chunks[std::size_t(k)]->poly.Get();
}

std::size_t PreviewMeshLayer::chunkKnots(int k) const {
    if (k < 0 || k >= chunkCount()) return 0;
    const int rows = std::clamp(m_grid.rows() - k * kChunkRows, 0, kChunkRows + 1);
    return std::size_t(rows) * std::size_t(m_grid.cols());
}

int PreviewMeshLayer::chunkStride(int k) const {
    return k < 0 || k >= chunkCount() ? 0 : m_impl->chunks[std::size_t(k)]->stride;
}

namespace {
int checkedStride(int stride) {
    if (stride < 1 || stride > kMaxPreviewStride || (stride & (stride - 1)) != 0)
        throw InvalidArgument("preview: level-of-detail stride " + std::to_string(stride) +
                              " is not a power of two in 1.." + std::to_string(kMaxPreviewStride));
    return stride;
}
}  // namespace

void PreviewMeshLayer::setStride(int stride) {
    m_impl->stride = checkedStride(stride);
    for (auto& c : m_impl->chunks) c->target = stride;
}

void PreviewMeshLayer::setChunkTarget(int k, int stride) {
    checkedStride(stride);
    if (k >= 0 && k < chunkCount()) m_impl->chunks[std::size_t(k)]->target = stride;
}

int PreviewMeshLayer::streamingStride() const noexcept { return m_impl->stride; }

int PreviewMeshLayer::refine(int maxChunks) {
    Impl& d = *m_impl;
    if (!d.haveReference) return 0;
    // Stale colours (new curvature values: a few bands per result) are redrawn at once; changes
    // to a finer stride (up to every band) at most maxChunks per call.
    int done = 0, strideChanges = 0;
    // Coarsening is not limited: a coarser band is cheap to rebuild and to draw (the frame after
    // an idle period would otherwise draw the fine bands until they all came back).
    for (int k = 0; k < chunkCount(); ++k) {
        Chunk& c = *d.chunks[std::size_t(k)];
        if (k * kChunkRows >= m_grid.rows() || (c.stride == c.target && !c.stale)) continue;
        if (c.stride != c.target && (c.stride == 0 || c.target < c.stride)) {
            if (strideChanges == maxChunks) continue;
            ++strideChanges;
        }
        d.rebuildChunk(m_grid, k, c.target);
        ++done;
    }
    return done;
}

bool PreviewMeshLayer::refined() const {
    for (int k = 0; k < chunkCount(); ++k) {
        const Chunk& c = *m_impl->chunks[std::size_t(k)];
        if (k * kChunkRows < m_grid.rows() && (c.stride != c.target || c.stale)) return false;
    }
    return true;
}

std::size_t PreviewMeshLayer::drawnKnots() const {
    std::size_t n = 0;
    for (const auto& c : m_impl->chunks) n += c->drawn;
    return n;
}

void PreviewMeshLayer::setColorMode(PreviewColorMode mode, const CurvatureColorScale& scale) {
    Impl& d = *m_impl;
    const bool wasCurvature = isCurvatureMode(d.mode);
    d.mode = mode;
    d.scale = scale;
    if (isCurvatureMode(mode) && !wasCurvature) {
        // Values were not kept up to date while off: recompute every row.
        const std::size_t n = m_grid.knotCount();
        d.mean.assign(n, std::numeric_limits<float>::quiet_NaN());
        d.gaussian.assign(n, std::numeric_limits<float>::quiet_NaN());
        if (d.reservedRows > 0 && m_grid.cols() > 0) {
            d.mean.reserve(std::size_t(d.reservedRows) * std::size_t(m_grid.cols()));
            d.gaussian.reserve(d.mean.capacity());
        }
        d.growRows(m_grid.rows());
        d.markCurvatureStale(0, m_grid.rows() - 1);
    }
    for (auto& c : d.chunks) {
        c->stale = true;
        d.applyMode(*c);
    }
}

PreviewColorMode PreviewMeshLayer::colorMode() const noexcept { return m_impl->mode; }

std::optional<CurvatureJob> PreviewMeshLayer::takeCurvatureJob(std::uint64_t generation) {
    Impl& d = *m_impl;
    const int gridRows = m_grid.rows(), cols = m_grid.cols();
    if (!isCurvatureMode(d.mode) || d.jobOut || gridRows == 0 || d.mean.size() != m_grid.knotCount()) return std::nullopt;
    if (!d.windowChosen && gridRows >= Impl::kRowsToChooseWindow) {
        // Once per mesh: a window for the scan's noise; every row computed so far is redone with it.
        d.curvParams = meshCurvatureAuto(m_grid, d.curvParams);
        d.windowChosen = true;
        if (d.curvParams.rowStride != 1 || d.curvParams.colStride != 1) d.markCurvatureStale(0, gridRows - 1);
    }
    const std::vector<std::uint8_t>& need = d.neededRows(gridRows);
    // The stale drawn rows, nearest the scan front (the last rows) first, up to kMaxJobKnots knots.
    std::vector<CurvatureTarget> targets;
    std::size_t knots = 0;
    for (int r = gridRows - 1; r >= 0 && knots < kMaxJobKnots; --r) {
        const std::uint8_t t = need[std::size_t(r)];
        if (!d.rowStale(std::size_t(r), t)) continue;
        targets.push_back({r, int(t), d.curvEpoch[std::size_t(r)]});
        knots += std::size_t(sampleColumnCount(cols, t));
    }
    if (targets.empty()) return std::nullopt;
    std::reverse(targets.begin(), targets.end());
    // Segments: each target row +- the fit window's reach (clipped to the mesh), overlapping ones merged.
    const int radius = d.curvatureReach();
    CurvatureJob job;
    job.meshId = m_meshId;
    job.rowStride = d.curvParams.rowStride;
    job.colStride = d.curvParams.colStride;
    job.generation = generation;
    job.cols = cols;
    int segLo = 0, segHi = -1;
    std::vector<CurvatureTarget> segTargets;
    auto flush = [&] {
        if (segTargets.empty()) return;
        CurvatureSegment seg;
        seg.firstRow = segLo;
        seg.rows = QuadGrid(segHi - segLo + 1, cols);
        const std::size_t base = m_grid.index(segLo, 0), n = seg.rows.knotCount();
        std::copy_n(m_grid.positions().begin() + std::ptrdiff_t(base), n, seg.rows.positions().begin());
        std::copy_n(m_grid.weights().begin() + std::ptrdiff_t(base), n, seg.rows.weights().begin());
        std::copy_n(m_grid.validity().begin() + std::ptrdiff_t(base), n, seg.rows.validity().begin());
        seg.targets = std::move(segTargets);
        segTargets.clear();
        job.segments.push_back(std::move(seg));
    };
    for (const CurvatureTarget& t : targets) {
        const int lo = std::max(0, t.row - radius), hi = std::min(gridRows - 1, t.row + radius);
        if (segTargets.empty() || lo > segHi + 1) {
            flush();
            segLo = lo;
        }
        segHi = hi;
        segTargets.push_back(t);
    }
    flush();
    d.jobOut = true;
    return job;
}

void PreviewMeshLayer::dropCurvatureJob() { m_impl->jobOut = false; }

void PreviewMeshLayer::applyCurvature(const CurvatureRows& rows) {
    Impl& d = *m_impl;
    d.jobOut = false;
    if (rows.cols != m_grid.cols() || d.mean.size() != m_grid.knotCount()) return;  // the mesh was replaced meanwhile
    const int cols = m_grid.cols();
    std::size_t v = 0;
    for (const CurvatureTarget& t : rows.targets) {
        const std::size_t n = std::size_t(sampleColumnCount(cols, t.stride));
        if (t.row < 0 || t.row >= m_grid.rows() || v + n > rows.gaussian.size() || v + n > rows.mean.size()) return;
        const std::size_t base = m_grid.index(t.row, 0);
        for (std::size_t j = 0; j < n; ++j, ++v) {
            const std::size_t i = base + std::size_t(sampleColumn(int(j), cols, t.stride));
            d.gaussian[i] = rows.gaussian[v];
            d.mean[i] = rows.mean[v];
        }
        // Rows changed after the job was taken keep these (nearly right) values but stay stale.
        if (d.curvEpoch[std::size_t(t.row)] == t.epoch) d.curvHave[std::size_t(t.row)] = std::uint8_t(t.stride);
        ++d.rowsComputed;
        d.knotsComputed += n;
        int first = 0, last = 0;
        Impl::chunkRange(t.row, t.row, first, last);
        for (int k = first; k <= last && k < chunkCount(); ++k) d.chunks[std::size_t(k)]->stale = true;
    }
}

bool PreviewMeshLayer::curvaturePending() const {
    const Impl& d = *m_impl;
    if (!isCurvatureMode(d.mode)) return false;
    return d.jobOut || curvatureLagRows() > 0;
}

int PreviewMeshLayer::curvatureLagRows() const {
    Impl& d = *m_impl;
    if (!isCurvatureMode(d.mode) || d.curvHave.size() < std::size_t(m_grid.rows())) return 0;
    const std::vector<std::uint8_t>& need = d.neededRows(m_grid.rows());
    for (int r = 0; r < m_grid.rows(); ++r)
        if (d.rowStale(std::size_t(r), need[std::size_t(r)])) return m_grid.rows() - r;
    return 0;
}

std::size_t PreviewMeshLayer::curvatureKnotsComputed() const noexcept { return m_impl->knotsComputed; }

std::size_t PreviewMeshLayer::curvatureRowsComputed() const noexcept { return m_impl->rowsComputed; }
const std::vector<float>& PreviewMeshLayer::liveGaussianCurvature() const noexcept { return m_impl->gaussian; }
const std::vector<float>& PreviewMeshLayer::liveMeanCurvature() const noexcept { return m_impl->mean; }

int PreviewMeshLayer::chunksToUpload() const noexcept {
    int n = 0;
    for (const auto& c : m_impl->chunks) n += c->modified;
    return n;
}

void PreviewMeshLayer::markRendered() noexcept {
    for (auto& c : m_impl->chunks) c->modified = false;
}

void PreviewMeshLayer::Impl::rebuildGaps(const QuadGrid& grid, const std::vector<Gap>& gaps) {
    fillGapOverlay(grid, gaps, gapFill, gapOutline);
}

void PreviewMeshLayer::setDepthOffsetUnits(double unitsPerSensor) {
    Impl& d = *m_impl;
    const double units = unitsPerSensor * std::max(0, m_sensor);
    if (units == d.depthUnits) return;  // a change re-uploads the bands (the mappers' time)
    d.depthUnits = units;
    for (auto& c : d.chunks)
        vtkPolyDataMapper::SafeDownCast(c->actor->GetMapper())->SetRelativeCoincidentTopologyPolygonOffsetParameters(0.0, units);
    vtkPolyDataMapper::SafeDownCast(d.gapFillActor->GetMapper())->SetRelativeCoincidentTopologyPolygonOffsetParameters(0.0, units);
}

double PreviewMeshLayer::depthOffsetUnits() const noexcept { return m_impl->depthUnits; }

MeshCurvatureParams PreviewMeshLayer::liveCurvatureParams() const { return m_impl->curvParams; }

}  // namespace qs::ui
