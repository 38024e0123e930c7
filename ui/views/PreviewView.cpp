#include "ui/views/PreviewView.h"

#include "core/common/Error.h"
#include "ui/common/CameraFit.h"
#include "ui/common/PreviewColors.h"
#include "ui/views/PreviewCurvatureWorker.h"

#include <QComboBox>
#include <QElapsedTimer>
#include <QHBoxLayout>
#include <QLabel>
#include <QMetaObject>
#include <QSurfaceFormat>
#include <QTimer>
#include <QVBoxLayout>
#include <QVTKOpenGLNativeWidget.h>
#include <vtkCallbackCommand.h>
#include <vtkCamera.h>
#include <vtkCoordinate.h>
#include <vtkGenericOpenGLRenderWindow.h>
#include <vtkLookupTable.h>
#include <vtkMapper.h>
#include <vtkRenderWindowInteractor.h>
#include <vtkRenderer.h>
#include <vtkScalarBarActor.h>
#include <vtkSmartPointer.h>
#include <vtkTextProperty.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <string>

namespace qs::ui {
namespace {

bool isCurvature(PreviewColorMode m) { return m == PreviewColorMode::Gaussian || m == PreviewColorMode::Mean; }

// Axis-aligned box against the camera frustum (planes a x + b y + c z + d >= 0 inside).
bool boxInFrustum(const double b[6], const double planes[24]) {
    for (int p = 0; p < 6; ++p) {
        const double* n = planes + 4 * p;
        const double x = n[0] >= 0 ? b[1] : b[0], y = n[1] >= 0 ? b[3] : b[2], z = n[2] >= 0 ? b[5] : b[4];
        if (n[0] * x + n[1] * y + n[2] * z + n[3] < 0) return false;
    }
    return true;
}

// Mesh rows reserved from the plan (virtual memory only), at most this many knots per mesh.
constexpr std::size_t kMaxReservedKnots = std::size_t(1) << 26;

}  // namespace

struct PreviewView::Impl {
    QVTKOpenGLNativeWidget* widget = nullptr;
    QComboBox* modeCombo = nullptr;
    vtkSmartPointer<vtkGenericOpenGLRenderWindow> window;
    vtkSmartPointer<vtkRenderer> renderer;
    vtkSmartPointer<vtkCallbackCommand> interactionObserver;
    vtkSmartPointer<vtkLookupTable> legendLut;
    vtkSmartPointer<vtkScalarBarActor> legend;
    std::map<int, std::unique_ptr<PreviewMeshLayer>> layers;
    std::unique_ptr<PreviewCurvatureWorker> worker;
    std::uint64_t generation = 0;
    QTimer renderTimer;
    QTimer idleTimer;  // fires when snapshots stopped: idle level of detail
    QElapsedTimer sinceRender, sinceSnapshot;
    bool follow = true;     // reset the camera while the scan grows, until the user moves it
    bool cameraSet = false;
    bool synchronous = false;
    std::size_t fixedBudget = 0;
    PreviewLodParams lod;
    PreviewColorMode mode = PreviewColorMode::Pass;
    CurvatureColorScale gaussianScale{-0.004, 0.004};
    CurvatureColorScale meanScale{-0.05, 0.05};
    FrameStats stats;

    const CurvatureColorScale& scaleOf(PreviewColorMode m) const {
        return m == PreviewColorMode::Gaussian ? gaussianScale : meanScale;
    }

    bool allBounds(double b[6]) const {
        bool any = false;
        for (const auto& [id, layer] : layers) {
            double lb[6];
            if (!layer->bounds(lb)) continue;
            if (!any) std::copy(lb, lb + 6, b);
            for (int a = 0; a < 3; ++a) {
                b[2 * a] = std::min(b[2 * a], lb[2 * a]);
                b[2 * a + 1] = std::max(b[2 * a + 1], lb[2 * a + 1]);
            }
            any = true;
        }
        return any;
    }

    /// Two sensors of a pass measure the same surface where their views overlap, each with its
    /// own noise (and a small decalibration): drawn at their true depths the two surfaces
    /// interleave pixel by pixel, a speckled two-tone patchwork that hides the shape and which
    /// sensor covered what. So sensor k's surfaces are drawn k x kSensorDepthSeparationMm farther
    /// from the camera (PreviewMeshLayer::setDepthOffsetUnits): sensor 0 wherever it measured,
    /// sensor 1 where only it did; a real step larger than that still shows in depth order. The
    /// offset is in window-depth units (VTK adds 1.6e-5 per unit), so it is converted here at the
    /// meshes' centre from the current clipping range, rounded to a power of two so that zooming
    /// re-uploads the bands only when the scale changed by 2x.
    static constexpr double kSensorDepthSeparationMm = 0.25;
    void updateSensorDepthOffset() {
        double b[6];
        if (!allBounds(b)) return;
        vtkCamera* cam = renderer->GetActiveCamera();
        double range[2], pos[3], dir[3];
        cam->GetClippingRange(range);
        cam->GetPosition(pos);
        cam->GetDirectionOfProjection(dir);
        const double n = range[0], f = range[1];
        if (!(f > n && n > 0)) return;
        double z = 0;
        for (int a = 0; a < 3; ++a) z += (0.5 * (b[2 * a] + b[2 * a + 1]) - pos[a]) * dir[a];
        z = std::clamp(z, n, f);
        // window depth w(z) = f (z - n) / ((f - n) z) (perspective), (z - n) / (f - n) (parallel)
        const double dwdz = cam->GetParallelProjection() ? 1.0 / (f - n) : n * f / ((f - n) * z * z);
        const double units = kSensorDepthSeparationMm * dwdz / 1.6e-5;
        const double rounded = std::exp2(std::round(std::log2(std::clamp(units, 1.0, 1e6))));
        for (auto& [id, layer] : layers) layer->setDepthOffsetUnits(rounded);
    }

    void fitCamera() {
        double b[6];
        if (!allBounds(b)) return;
        vtkCamera* cam = renderer->GetActiveCamera();
        if (!cameraSet) {
            // An oblique view from the sensor side: the scanned (upper) surface faces the camera.
            cam->SetFocalPoint(0, 0, 0);
            cam->SetPosition(0, -0.6, 1.0);
            cam->SetViewUp(0, 1, 0);
            cam->OrthogonalizeViewUp();
            cameraSet = true;
        }
        fitCameraToBounds(renderer, b);
    }

    void updateLegend() {
        const bool on = isCurvature(mode);
        legend->SetVisibility(on);
        if (!on) return;
        const CurvatureColorScale& s = scaleOf(mode);
        legendLut->SetTableRange(s.minValue(), s.maxValue());
        legend->SetTitle(mode == PreviewColorMode::Gaussian ? "K (1/mm^2)" : "H (1/mm)");
        legend->Modified();
    }

    std::size_t streamingBudget() const {
        const int* size = window->GetSize();
        return fixedBudget ? fixedBudget : previewKnotBudget(size[0], size[1], true, lod);
    }

    // The level of detail of the next frame (PreviewLod.h): the streaming stride for every band
    // and, when idle, a finer one for the bands in view. Returns the budget used.
    std::size_t updateLod(bool streaming) {
        const int* size = window->GetSize();
        const std::size_t streamBudget = fixedBudget ? fixedBudget : previewKnotBudget(size[0], size[1], true, lod);
        const std::size_t idleBudget = fixedBudget ? fixedBudget : previewKnotBudget(size[0], size[1], false, lod);
        const std::size_t budget = streaming ? streamBudget : idleBudget;
        std::size_t total = 0;
        for (const auto& [id, layer] : layers) total += layer->grid().knotCount();
        const int streamStride = previewStrideForKnots(total, streamBudget);
        for (auto& [id, layer] : layers) layer->setStride(streamStride);
        if (streaming) return budget;
        double planes[24];
        vtkCamera* cam = renderer->GetActiveCamera();
        cam->GetFrustumPlanes(renderer->GetTiledAspectRatio(), planes);
        std::size_t visible = 0;
        std::vector<std::pair<PreviewMeshLayer*, int>> inView;
        for (auto& [id, layer] : layers)
            for (int k = 0; k < layer->chunkCount(); ++k) {
                double b[6];
                if (!layer->chunkBounds(k, b) || !boxInFrustum(b, planes)) continue;
                visible += layer->chunkKnots(k);
                inView.emplace_back(layer.get(), k);
            }
        const int idleStride = previewStrideForKnots(visible, budget);
        for (auto& [layer, k] : inView) layer->setChunkTarget(k, std::min(idleStride, streamStride));
        return budget;
    }
};

PreviewView::PreviewView(QWidget* parent) : QWidget(parent), m_impl(std::make_unique<Impl>()) {
    Impl& d = *m_impl;
    auto* layout = new QVBoxLayout(this);
    layout->setContentsMargins(0, 0, 0, 0);
    layout->setSpacing(2);
    auto* bar = new QHBoxLayout;
    bar->setContentsMargins(4, 2, 4, 0);
    auto* label = new QLabel(tr("Colour:"), this);
    d.modeCombo = new QComboBox(this);
    d.modeCombo->addItem(tr("Pass / sensor"), int(PreviewColorMode::Pass));
    d.modeCombo->addItem(tr("Gaussian curvature K"), int(PreviewColorMode::Gaussian));
    d.modeCombo->addItem(tr("Mean curvature H"), int(PreviewColorMode::Mean));
    d.modeCombo->addItem(tr("Gaps only"), int(PreviewColorMode::Gaps));
    d.modeCombo->setToolTip(tr("Colour the growing meshes by pass, by live mesh curvature (computed for the new rows "
                               "while the scan runs) or neutrally so that only the gaps stand out"));
    label->setBuddy(d.modeCombo);
    bar->addWidget(label);
    bar->addWidget(d.modeCombo);
    bar->addStretch(1);
    layout->addLayout(bar);
    connect(d.modeCombo, QOverload<int>::of(&QComboBox::currentIndexChanged), this,
            [this](int index) { setColorMode(PreviewColorMode(m_impl->modeCombo->itemData(index).toInt())); });

    d.widget = new QVTKOpenGLNativeWidget(this);
    // No multisampling: on software OpenGL every sample is shaded and resolved (profile: the
    // rasteriser threads are the frame's cost).
    QSurfaceFormat fmt = d.widget->format();
    fmt.setSamples(0);
    d.widget->setFormat(fmt);
    d.widget->setToolTip(tr("Live preview: drag to rotate, wheel to zoom, R to refit the view"));
    layout->addWidget(d.widget, 1);
    d.window = vtkSmartPointer<vtkGenericOpenGLRenderWindow>::New();
    d.window->SetMultiSamples(0);
    d.widget->setRenderWindow(d.window);
    d.renderer = vtkSmartPointer<vtkRenderer>::New();
    d.renderer->SetBackground(kBackgroundColor[0] / 255.0, kBackgroundColor[1] / 255.0,
                              kBackgroundColor[2] / 255.0);
    d.renderer->SetUseDepthPeeling(false);
    d.renderer->SetUseFXAA(false);
    d.window->AddRenderer(d.renderer);
    vtkMapper::SetResolveCoincidentTopologyToPolygonOffset();

    d.legendLut = vtkSmartPointer<vtkLookupTable>::New();
    d.legendLut->SetNumberOfTableValues(256);
    for (int i = 0; i < 256; ++i) {
        const Rgb c = CurvatureColorScale::rampColor(double(i) / 255.0);
        d.legendLut->SetTableValue(i, c[0] / 255.0, c[1] / 255.0, c[2] / 255.0, 1.0);
    }
    d.legend = vtkSmartPointer<vtkScalarBarActor>::New();
    d.legend->SetLookupTable(d.legendLut);
    d.legend->SetNumberOfLabels(5);
    d.legend->SetLabelFormat("%-#6.3g");
    d.legend->SetPosition(0.88, 0.1);
    d.legend->SetWidth(0.1);
    d.legend->SetHeight(0.8);
    d.legend->GetTitleTextProperty()->SetFontSize(14);
    d.legend->GetLabelTextProperty()->SetFontSize(12);
    d.legend->SetVisibility(false);
    d.renderer->AddViewProp(d.legend);

    d.interactionObserver = vtkSmartPointer<vtkCallbackCommand>::New();
    d.interactionObserver->SetClientData(this);
    d.interactionObserver->SetCallback([](vtkObject*, unsigned long event, void* client, void*) {
        auto* self = static_cast<PreviewView*>(client);
        if (event == vtkCommand::StartInteractionEvent) self->m_impl->follow = false;
        // The view changed: the bands in view (and so the idle level of detail) may differ.
        if (event == vtkCommand::EndInteractionEvent) self->requestRender();
    });
    if (auto* interactor = d.window->GetInteractor()) {
        interactor->AddObserver(vtkCommand::StartInteractionEvent, d.interactionObserver);
        interactor->AddObserver(vtkCommand::EndInteractionEvent, d.interactionObserver);
    }

    // Renders are coalesced: snapshots mark the view dirty, the timer renders at most once per
    // kFrameIntervalMs.
    d.renderTimer.setSingleShot(true);
    connect(&d.renderTimer, &QTimer::timeout, this, &PreviewView::renderNow);
    d.idleTimer.setSingleShot(true);
    connect(&d.idleTimer, &QTimer::timeout, this, &PreviewView::requestRender);
    d.sinceRender.start();
    d.sinceSnapshot.start();
}

PreviewView::~PreviewView() {
    m_impl->worker.reset();  // joins: no result is delivered after this
    m_impl->layers.clear();
}

void PreviewView::requestRender() {
    Impl& d = *m_impl;
    if (d.renderTimer.isActive()) return;
    const qint64 wait = std::max<qint64>(0, kFrameIntervalMs - d.sinceRender.elapsed());
    d.renderTimer.start(int(wait));
}

void PreviewView::applySnapshot(const SessionSnapshot& snapshot) {
    Impl& d = *m_impl;
    QElapsedTimer timer;
    timer.start();
    int chunks = 0;
    // A snapshot means streaming: every band gets the streaming stride of the meshes' size after
    // this snapshot before its rows are applied, so the touched bands are built (and their live
    // curvature computed) at the stride they are drawn with, also the first rows of a new mesh.
    std::size_t total = 0;
    for (const auto& [id, layer] : d.layers) total += layer->grid().knotCount();
    for (const MeshRowsUpdate& u : snapshot.meshes) {
        auto it = d.layers.find(u.meshId);
        const std::size_t before = it == d.layers.end() ? 0 : it->second->grid().knotCount();
        const std::size_t after = std::size_t(std::max(0, u.rows)) * std::size_t(std::max(0, u.cols));
        if (after > before) total += after - before;
    }
    const int streamStride = previewStrideForKnots(total, d.streamingBudget());
    for (auto& [id, layer] : d.layers) layer->setStride(streamStride);
    for (const MeshRowsUpdate& u : snapshot.meshes) {
        auto& layer = d.layers[u.meshId];
        if (!layer) {
            layer = std::make_unique<PreviewMeshLayer>(d.renderer, u.meshId, u.pass, u.sensor);
            if (snapshot.progress.scanlinesTotal > 0 && u.cols > 0)
                layer->reserveRows(int(std::min<std::size_t>(snapshot.progress.scanlinesTotal,
                                                             kMaxReservedKnots / std::size_t(u.cols))));
            layer->setStride(streamStride);
            if (d.mode != PreviewColorMode::Pass) layer->setColorMode(d.mode, d.scaleOf(d.mode));
        }
        layer->apply(u);
        chunks += layer->lastChunksRebuilt();
    }
    d.stats.lastUpdateMs = double(timer.nsecsElapsed()) * 1e-6;
    d.stats.lastChunksRebuilt = chunks;
    ++d.stats.snapshots;
    d.sinceSnapshot.restart();
    if (d.follow) d.fitCamera();
    scheduleCurvatureJobs();
    requestRender();
}

void PreviewView::clear() {
    Impl& d = *m_impl;
    d.layers.clear();
    ++d.generation;
    d.follow = true;
    requestRender();
}

void PreviewView::resetCamera() {
    m_impl->follow = true;
    m_impl->fitCamera();
    renderNow();
}

bool PreviewView::focusGap(int meshId, int gapId) {
    Impl& d = *m_impl;
    auto it = d.layers.find(meshId);
    if (it == d.layers.end()) return false;
    for (const Gap& g : it->second->gaps()) {
        if (g.id != gapId) continue;
        const Eigen::Vector3d size = (g.bboxMaxMm - g.bboxMinMm).cwiseMax(Eigen::Vector3d::Constant(1.0));
        const Eigen::Vector3d lo = g.centroidMm - 1.5 * size, hi = g.centroidMm + 1.5 * size;
        double b[6] = {lo.x(), hi.x(), lo.y(), hi.y(), lo.z(), hi.z()};
        vtkCamera* cam = d.renderer->GetActiveCamera();
        const Eigen::Vector3d shift = g.centroidMm - Eigen::Vector3d(cam->GetFocalPoint());
        cam->SetFocalPoint(g.centroidMm.data());
        double pos[3];
        cam->GetPosition(pos);
        cam->SetPosition(pos[0] + shift.x(), pos[1] + shift.y(), pos[2] + shift.z());
        fitCameraToBounds(d.renderer, b);
        d.follow = false;
        renderNow();
        return true;
    }
    return false;
}

void PreviewView::renderNow() {
    Impl& d = *m_impl;
    d.renderTimer.stop();
    QElapsedTimer timer;
    timer.start();
    // Idle only once the snapshots stopped for idleAfterMs, also when the meshes are finished: the
    // frame of the last scanline (and the next pass's first ones) keep the streaming detail.
    const bool streaming = !d.layers.empty() && d.sinceSnapshot.elapsed() < d.lod.idleAfterMs;
    d.stats.knotBudget = d.updateLod(streaming);
    // Bands whose target stride became finer need values at their new knots.
    scheduleCurvatureJobs();
    // While streaming, a few bands per frame move to a finer stride (no frame rebuilds them all);
    // when idle, as many as fit in one frame interval, then the next frame continues.
    bool more = false;
    for (auto& [id, layer] : d.layers) {
        if (streaming) {
            more |= layer->refine(2) > 0;
        } else {
            while (layer->refine(1) > 0) {
                if (timer.elapsed() > kFrameIntervalMs) {
                    more = true;
                    break;
                }
            }
        }
    }
    int uploads = 0;
    std::size_t drawn = 0;
    for (const auto& [id, layer] : d.layers) {
        uploads += layer->chunksToUpload();
        drawn += layer->drawnKnots();
    }
    d.renderer->ResetCameraClippingRange();
    d.updateSensorDepthOffset();
    d.window->Render();
    if (d.synchronous) d.window->WaitForCompletion();
    for (auto& [id, layer] : d.layers) layer->markRendered();
    d.sinceRender.restart();
    d.stats.lastRenderMs = double(timer.nsecsElapsed()) * 1e-6;
    d.stats.lastUploads = uploads;
    d.stats.uploads += std::size_t(uploads);
    d.stats.drawnKnots = drawn;
    d.stats.streaming = streaming;
    d.stats.curvatureLagRows = 0;
    for (const auto& [id, layer] : d.layers) d.stats.curvatureLagRows = std::max(d.stats.curvatureLagRows, layer->curvatureLagRows());
    ++d.stats.frames;
    emit frameRendered(d.stats.lastRenderMs);
    if (more) requestRender();
    // Idle refinement starts once the snapshots stop.
    if (streaming) d.idleTimer.start(d.lod.idleAfterMs + 1);
}

bool PreviewView::detailComplete() const {
    const Impl& d = *m_impl;
    if (d.stats.frames == 0 || d.stats.streaming) return false;
    for (const auto& [id, layer] : d.layers)
        if (!layer->refined()) return false;
    return true;
}

void PreviewView::scheduleCurvatureJobs() {
    Impl& d = *m_impl;
    if (!isCurvature(d.mode)) return;
    if (!d.worker) {
        d.worker = std::make_unique<PreviewCurvatureWorker>([this](CurvatureRows rows) {
            // Worker thread: hand the values to the GUI thread by value (the view outlives the
            // worker, and posted calls die with the view).
            auto shared = std::make_shared<CurvatureRows>(std::move(rows));
            QMetaObject::invokeMethod(this, [this, shared] { onCurvatureRows(*shared); }, Qt::QueuedConnection);
        });
    }
    for (auto& [id, layer] : d.layers) {
        std::optional<CurvatureJob> job = layer->takeCurvatureJob(d.generation);
        if (!job) continue;
        if (!d.worker->submit(std::move(*job))) layer->dropCurvatureJob();
    }
}

void PreviewView::onCurvatureRows(const CurvatureRows& rows) {
    Impl& d = *m_impl;
    if (rows.generation != d.generation) return;
    auto it = d.layers.find(rows.meshId);
    if (it == d.layers.end()) return;
    it->second->applyCurvature(rows);
    scheduleCurvatureJobs();
    requestRender();
}

void PreviewView::setColorMode(PreviewColorMode mode) {
    Impl& d = *m_impl;
    if (mode == d.mode) return;
    d.mode = mode;
    for (auto& [id, layer] : d.layers) layer->setColorMode(mode, d.scaleOf(mode));
    d.updateLegend();
    const int index = d.modeCombo->findData(int(mode));
    if (index >= 0 && index != d.modeCombo->currentIndex()) {
        const QSignalBlocker block(d.modeCombo);
        d.modeCombo->setCurrentIndex(index);
    }
    scheduleCurvatureJobs();
    requestRender();
    emit colorModeChanged(mode);
}

PreviewColorMode PreviewView::colorMode() const { return m_impl->mode; }

void PreviewView::setCurvatureRange(PreviewColorMode quantity, double minValue, double maxValue) {
    Impl& d = *m_impl;
    if (!isCurvature(quantity))
        throw InvalidArgument("preview: a curvature range is set for K or H, not for colour mode " +
                              std::to_string(int(quantity)));
    (quantity == PreviewColorMode::Gaussian ? d.gaussianScale : d.meanScale) = CurvatureColorScale(minValue, maxValue);
    if (quantity == d.mode) {
        for (auto& [id, layer] : d.layers) layer->setColorMode(d.mode, d.scaleOf(d.mode));
        d.updateLegend();
        requestRender();
    }
}

CurvatureColorScale PreviewView::colorScale(PreviewColorMode quantity) const { return m_impl->scaleOf(quantity); }
bool PreviewView::legendVisible() const { return m_impl->legend->GetVisibility() != 0; }

std::pair<double, double> PreviewView::legendRange() const {
    const double* r = m_impl->legendLut->GetTableRange();
    return {r[0], r[1]};
}

QComboBox* PreviewView::colorModeCombo() const { return m_impl->modeCombo; }

void PreviewView::setLiveCurvature(bool on, double rangePerMm) {
    if (on) setCurvatureRange(PreviewColorMode::Mean, -rangePerMm, rangePerMm);
    setColorMode(on ? PreviewColorMode::Mean : PreviewColorMode::Pass);
}

bool PreviewView::liveCurvature() const { return isCurvature(m_impl->mode); }

const std::vector<float>* PreviewView::liveGaussianCurvature(int meshId) const {
    auto it = m_impl->layers.find(meshId);
    return it == m_impl->layers.end() ? nullptr : &it->second->liveGaussianCurvature();
}

const std::vector<float>* PreviewView::liveMeanCurvature(int meshId) const {
    auto it = m_impl->layers.find(meshId);
    return it == m_impl->layers.end() ? nullptr : &it->second->liveMeanCurvature();
}

bool PreviewView::liveCurvaturePending() const {
    for (const auto& [id, layer] : m_impl->layers)
        if (layer->curvaturePending()) return true;
    return false;
}

PreviewView::LiveCurvatureStats PreviewView::liveCurvatureStats() const {
    LiveCurvatureStats s;
    for (const auto& [id, layer] : m_impl->layers) s.lagRows = std::max(s.lagRows, layer->curvatureLagRows());
    if (const PreviewCurvatureWorker* w = m_impl->worker.get()) {
        s.knotsFitted = w->knotsFitted();
        s.rowsComputed = w->rowsComputed();
        s.workerCpuMs = w->cpuMs();
        s.workerBusyMs = w->busyMs();
    }
    return s;
}

std::size_t PreviewView::liveCurvatureRowsComputed(int meshId) const {
    auto it = m_impl->layers.find(meshId);
    return it == m_impl->layers.end() ? 0 : it->second->curvatureRowsComputed();
}

void PreviewView::setKnotBudget(std::size_t knots) { m_impl->fixedBudget = knots; }
void PreviewView::setLodParams(const PreviewLodParams& params) { m_impl->lod = params; }
void PreviewView::setSynchronousRendering(bool on) { m_impl->synchronous = on; }

QImage PreviewView::grabFrame() {
    renderNow();
    return m_impl->widget->grabFramebuffer();
}

QPointF PreviewView::projectToPixel(const Eigen::Vector3d& p) const {
    auto coord = vtkSmartPointer<vtkCoordinate>::New();
    coord->SetCoordinateSystemToWorld();
    coord->SetValue(p.x(), p.y(), p.z());
    const double* display = coord->GetComputedDoubleDisplayValue(m_impl->renderer);
    const int* size = m_impl->window->GetSize();
    return QPointF(display[0], double(size[1]) - 1.0 - display[1]);
}

QSize PreviewView::viewportSize() const {
    const int* size = m_impl->window->GetSize();
    return QSize(size[0], size[1]);
}

std::vector<int> PreviewView::meshIds() const {
    std::vector<int> ids;
    for (const auto& [id, layer] : m_impl->layers) ids.push_back(id);
    return ids;
}

const QuadGrid* PreviewView::meshGrid(int meshId) const {
    auto it = m_impl->layers.find(meshId);
    return it == m_impl->layers.end() ? nullptr : &it->second->grid();
}

const std::vector<Gap>* PreviewView::meshGaps(int meshId) const {
    auto it = m_impl->layers.find(meshId);
    return it == m_impl->layers.end() ? nullptr : &it->second->gaps();
}

const PreviewMeshLayer* PreviewView::meshLayer(int meshId) const {
    auto it = m_impl->layers.find(meshId);
    return it == m_impl->layers.end() ? nullptr : it->second.get();
}

PreviewView::FrameStats PreviewView::frameStats() const { return m_impl->stats; }

}  // namespace qs::ui
