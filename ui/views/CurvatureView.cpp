#include "ui/views/CurvatureView.h"

#include "ui/common/CameraFit.h"
#include "ui/common/GridPolyData.h"
#include "ui/common/PreviewColors.h"

#include <QVBoxLayout>
#include <QVTKOpenGLNativeWidget.h>
#include <vtkActor.h>
#include <vtkCallbackCommand.h>
#include <vtkCamera.h>
#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkCellPicker.h>
#include <vtkCoordinate.h>
#include <vtkFloatArray.h>
#include <vtkGenericOpenGLRenderWindow.h>
#include <vtkLookupTable.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkProperty.h>
#include <vtkRenderWindowInteractor.h>
#include <vtkRenderer.h>
#include <vtkScalarBarActor.h>
#include <vtkSmartPointer.h>
#include <vtkTextProperty.h>
#include <vtkUnsignedCharArray.h>

#include <algorithm>

namespace qs::ui {

namespace {
// Left edge of the legend's strip, as a fraction of the view's width.
constexpr double kLegendStripStart = 0.8;
}  // namespace

struct CurvatureView::Impl {
    CurvatureView* self = nullptr;
    QVTKOpenGLNativeWidget* widget = nullptr;
    vtkSmartPointer<vtkGenericOpenGLRenderWindow> window;
    vtkSmartPointer<vtkRenderer> renderer, legendRenderer;
    vtkSmartPointer<vtkPolyData> poly;
    vtkSmartPointer<vtkPolyDataMapper> mapper;
    vtkSmartPointer<vtkActor> actor;
    vtkSmartPointer<vtkLookupTable> lut;
    vtkSmartPointer<vtkScalarBarActor> legend;
    vtkSmartPointer<vtkPolyData> markers;
    vtkSmartPointer<vtkActor> markerActor;
    vtkSmartPointer<vtkPolyData> glyphs;
    vtkSmartPointer<vtkActor> glyphActor;
    vtkSmartPointer<vtkCellPicker> picker;
    vtkSmartPointer<vtkCallbackCommand> clickObserver;
    bool probe = false;
    // Camera fit of the last setGrid, redone at the first render after it: only then does the
    // render window have the view's real size (a grid set while its tab is hidden would be fitted
    // to a stale aspect and cut at the sides).
    vtkSmartPointer<vtkCallbackCommand> renderObserver;
    double fitBounds[6] = {1, -1, 1, -1, 1, -1};
    bool fitPending = false;

    void fitCamera() {
        vtkCamera* cam = renderer->GetActiveCamera();
        cam->SetFocalPoint(0, 0, 0);
        cam->SetPosition(0, -0.6, 1.0);
        cam->SetViewUp(0, 1, 0);
        cam->OrthogonalizeViewUp();
        if (fitBounds[0] <= fitBounds[1]) fitCameraToBounds(renderer, fitBounds);
    }
    static void onRenderStart(vtkObject*, unsigned long, void* client, void*) {
        auto* d = static_cast<Impl*>(client);
        if (!d->fitPending) return;
        d->fitPending = false;
        d->fitCamera();
    }
    double lo = 0.0, hi = 1.0;

    static void onClick(vtkObject* caller, unsigned long, void* client, void*) {
        auto* d = static_cast<Impl*>(client);
        if (!d->probe) return;
        auto* interactor = static_cast<vtkRenderWindowInteractor*>(caller);
        const int* pos = interactor->GetEventPosition();
        if (d->picker->Pick(pos[0], pos[1], 0, d->renderer) && d->picker->GetCellId() >= 0) {
            const double* p = d->picker->GetPickPosition();
            emit d->self->pointPicked(Eigen::Vector3d(p[0], p[1], p[2]));
        }
        d->clickObserver->SetAbortFlag(1);  // no rotation while probing
    }
};

CurvatureView::CurvatureView(QWidget* parent) : QWidget(parent), m_impl(std::make_unique<Impl>()) {
    Impl& d = *m_impl;
    d.self = this;
    auto* layout = new QVBoxLayout(this);
    layout->setContentsMargins(0, 0, 0, 0);
    d.widget = new QVTKOpenGLNativeWidget(this);
    layout->addWidget(d.widget);
    d.window = vtkSmartPointer<vtkGenericOpenGLRenderWindow>::New();
    d.widget->setRenderWindow(d.window);
    d.renderer = vtkSmartPointer<vtkRenderer>::New();
    d.renderer->SetBackground(kBackgroundColor[0] / 255.0, kBackgroundColor[1] / 255.0, kBackgroundColor[2] / 255.0);
    d.window->AddRenderer(d.renderer);
    // The legend has a strip of its own on the right, so it never covers the surface (a scalar
    // bar inside the mesh's viewport hid a fifth of a view-filling mesh).
    d.renderer->SetViewport(0.0, 0.0, kLegendStripStart, 1.0);
    d.legendRenderer = vtkSmartPointer<vtkRenderer>::New();
    d.legendRenderer->SetViewport(kLegendStripStart, 0.0, 1.0, 1.0);
    d.legendRenderer->SetBackground(d.renderer->GetBackground());
    d.legendRenderer->InteractiveOff();  // clicks and camera moves go to the mesh's renderer
    d.window->AddRenderer(d.legendRenderer);

    d.poly = vtkSmartPointer<vtkPolyData>::New();
    d.lut = vtkSmartPointer<vtkLookupTable>::New();
    d.lut->SetHueRange(0.667, 0.0);  // blue (low) to red (high)
    d.lut->SetNumberOfTableValues(256);
    d.lut->SetNanColor(0.35, 0.35, 0.35, 1.0);
    d.lut->SetBelowRangeColor(0.75, 0.75, 0.75, 1.0);
    d.lut->SetAboveRangeColor(0.95, 0.95, 0.95, 1.0);
    d.lut->Build();
    d.mapper = vtkSmartPointer<vtkPolyDataMapper>::New();
    d.mapper->SetInputData(d.poly);
    d.mapper->SetLookupTable(d.lut);
    d.mapper->SetScalarModeToUsePointFieldData();
    d.mapper->SelectColorArray("curvature");
    d.mapper->SetUseLookupTableScalarRange(true);
    d.mapper->InterpolateScalarsBeforeMappingOn();
    d.mapper->ScalarVisibilityOn();
    d.actor = vtkSmartPointer<vtkActor>::New();
    d.actor->SetMapper(d.mapper);
    d.renderer->AddActor(d.actor);

    d.legend = vtkSmartPointer<vtkScalarBarActor>::New();
    d.legend->SetLookupTable(d.lut);
    d.legend->SetNumberOfLabels(5);
    d.legend->SetLabelFormat("%-#8.3g");
    // Wide enough for labels such as "0.000751" next to the bar in a 600 px view (1280 x 1024);
    // coordinates are normalised to the legend's strip.
    d.legend->SetPosition(0.03, 0.08);
    d.legend->SetPosition2(0.95, 0.84);
    d.legend->SetBarRatio(0.25);
    d.legend->UnconstrainedFontSizeOn();
    d.legend->GetLabelTextProperty()->SetFontSize(14);
    d.legend->GetTitleTextProperty()->SetFontSize(16);
    d.legend->VisibilityOff();
    d.legendRenderer->AddActor2D(d.legend);

    d.markers = vtkSmartPointer<vtkPolyData>::New();
    d.markers->SetPoints(vtkSmartPointer<vtkPoints>::New());
    auto markerMapper = vtkSmartPointer<vtkPolyDataMapper>::New();
    markerMapper->SetInputData(d.markers);
    markerMapper->ScalarVisibilityOff();
    d.markerActor = vtkSmartPointer<vtkActor>::New();
    d.markerActor->SetMapper(markerMapper);
    d.markerActor->GetProperty()->SetColor(1.0, 1.0, 1.0);
    d.markerActor->GetProperty()->SetPointSize(9.0f);
    d.markerActor->GetProperty()->RenderPointsAsSpheresOn();
    d.renderer->AddActor(d.markerActor);

    d.glyphs = vtkSmartPointer<vtkPolyData>::New();
    auto glyphMapper = vtkSmartPointer<vtkPolyDataMapper>::New();
    glyphMapper->SetInputData(d.glyphs);
    glyphMapper->SetScalarModeToUseCellData();
    glyphMapper->SetColorModeToDirectScalars();
    glyphMapper->ScalarVisibilityOn();
    d.glyphActor = vtkSmartPointer<vtkActor>::New();
    d.glyphActor->SetMapper(glyphMapper);
    d.glyphActor->GetProperty()->SetLighting(false);
    d.glyphActor->GetProperty()->SetLineWidth(2.0f);
    d.glyphActor->PickableOff();
    d.renderer->AddActor(d.glyphActor);

    d.picker = vtkSmartPointer<vtkCellPicker>::New();
    d.picker->SetTolerance(0.0005);
    d.picker->PickFromListOn();
    d.picker->AddPickList(d.actor);
    d.clickObserver = vtkSmartPointer<vtkCallbackCommand>::New();
    d.clickObserver->SetClientData(&d);
    d.clickObserver->SetCallback(&Impl::onClick);
    if (auto* interactor = d.window->GetInteractor())
        interactor->AddObserver(vtkCommand::LeftButtonPressEvent, d.clickObserver, 10.0f);
    d.renderObserver = vtkSmartPointer<vtkCallbackCommand>::New();
    d.renderObserver->SetClientData(&d);
    d.renderObserver->SetCallback(&Impl::onRenderStart);
    d.renderer->AddObserver(vtkCommand::StartEvent, d.renderObserver);
}

CurvatureView::~CurvatureView() = default;

void CurvatureView::setGrid(const QuadGrid& grid) {
    Impl& d = *m_impl;
    auto poly = vtkSmartPointer<vtkPolyData>::New();
    fillPolyData(grid, poly);
    d.poly->ShallowCopy(poly);
    // Bounds of the valid knots only (invalid knots keep arbitrary stored positions).
    double b[6] = {1, -1, 1, -1, 1, -1};
    bool any = false;
    for (std::size_t i = 0; i < grid.knotCount(); ++i) {
        if (!grid.validity()[i]) continue;
        const Eigen::Vector3f& p = grid.positions()[i];
        for (int a = 0; a < 3; ++a) {
            if (!any || p[a] < b[2 * a]) b[2 * a] = p[a];
            if (!any || p[a] > b[2 * a + 1]) b[2 * a + 1] = p[a];
        }
        any = true;
    }
    std::copy(b, b + 6, d.fitBounds);
    d.fitCamera();         // now, for callers that project before the next render
    d.fitPending = true;   // and again with the view's real aspect
}

void CurvatureView::clear() {
    m_impl->poly->Initialize();
    m_impl->legend->VisibilityOff();
    setMarkers({});
    setDirectionGlyphs({}, {}, {}, {}, 0.0);
}

void CurvatureView::setValues(const std::vector<float>& values, double lo, double hi, bool clamp,
                              const QString& title) {
    Impl& d = *m_impl;
    if (!(hi > lo)) hi = lo + 1e-12;
    auto scalars = vtkSmartPointer<vtkFloatArray>::New();
    scalars->SetName("curvature");
    scalars->SetNumberOfValues(vtkIdType(values.size()));
    std::copy(values.begin(), values.end(), scalars->GetPointer(0));
    if (d.poly->GetNumberOfPoints() == vtkIdType(values.size())) d.poly->GetPointData()->AddArray(scalars);
    d.lo = lo;
    d.hi = hi;
    d.lut->SetTableRange(lo, hi);
    d.lut->SetUseBelowRangeColor(!clamp);
    d.lut->SetUseAboveRangeColor(!clamp);
    d.lut->Build();
    d.legend->SetTitle(title.toStdString().c_str());
    d.legend->SetDrawBelowRangeSwatch(!clamp);
    d.legend->SetDrawAboveRangeSwatch(!clamp);
    d.legend->VisibilityOn();
    d.poly->Modified();
}

std::pair<double, double> CurvatureView::legendRange() const {
    const double* r = m_impl->legend->GetLookupTable()->GetRange();
    return {r[0], r[1]};
}

void CurvatureView::setMarkers(const std::vector<Eigen::Vector3d>& pts) {
    auto points = vtkSmartPointer<vtkPoints>::New();
    auto verts = vtkSmartPointer<vtkCellArray>::New();
    for (const auto& p : pts) {
        const vtkIdType id = points->InsertNextPoint(p.data());
        verts->InsertNextCell(1, &id);
    }
    m_impl->markers->SetPoints(points);
    m_impl->markers->SetVerts(verts);
    m_impl->markers->Modified();
}

void CurvatureView::setDirectionGlyphs(const std::vector<Eigen::Vector3d>& pts, const std::vector<Eigen::Vector3d>& dir1,
                                       const std::vector<Eigen::Vector3d>& dir2, const std::vector<Eigen::Vector3d>& normals,
                                       double lengthMm) {
    auto points = vtkSmartPointer<vtkPoints>::New();
    auto lines = vtkSmartPointer<vtkCellArray>::New();
    auto colors = vtkSmartPointer<vtkUnsignedCharArray>::New();
    colors->SetNumberOfComponents(3);
    colors->SetName("glyphColors");
    const std::size_t n = std::min({pts.size(), dir1.size(), dir2.size()});
    const double half = 0.5 * lengthMm;
    for (std::size_t i = 0; i < n; ++i) {
        Eigen::Vector3d lift = Eigen::Vector3d::Zero();
        if (i < normals.size() && normals[i].allFinite()) lift = normals[i] * (0.1 * lengthMm);
        // Drawn on both sides: the grid normal may face away from the camera.
        for (int side = 0; side < 2; ++side) {
            const Eigen::Vector3d c = side == 0 ? Eigen::Vector3d(pts[i] + lift) : Eigen::Vector3d(pts[i] - lift);
            for (int k = 0; k < 2; ++k) {
                const Eigen::Vector3d& d = k == 0 ? dir1[i] : dir2[i];
                const Eigen::Vector3d a = c - half * d, b = c + half * d;
                const vtkIdType ids[2] = {points->InsertNextPoint(a.data()), points->InsertNextPoint(b.data())};
                lines->InsertNextCell(2, ids);
                const Rgb& rgb = k == 0 ? kDir1Color : kDir2Color;
                colors->InsertNextTuple3(rgb[0], rgb[1], rgb[2]);
            }
        }
    }
    m_impl->glyphs->Initialize();
    m_impl->glyphs->SetPoints(points);
    m_impl->glyphs->SetLines(lines);
    m_impl->glyphs->GetCellData()->SetScalars(colors);
    m_impl->glyphs->Modified();
}

std::size_t CurvatureView::glyphSegments() const { return std::size_t(m_impl->glyphs->GetNumberOfLines()) / 2; }

void CurvatureView::setProbeMode(bool on) { m_impl->probe = on; }
bool CurvatureView::probeMode() const { return m_impl->probe; }

std::optional<Eigen::Vector3d> CurvatureView::pickAtPixel(const QPoint& pixel) const {
    Impl& d = *m_impl;
    const int* size = d.window->GetSize();
    if (!d.picker->Pick(pixel.x(), size[1] - 1 - pixel.y(), 0, d.renderer) || d.picker->GetCellId() < 0)
        return std::nullopt;
    const double* p = d.picker->GetPickPosition();
    return Eigen::Vector3d(p[0], p[1], p[2]);
}

QPointF CurvatureView::projectToPixel(const Eigen::Vector3d& p) const {
    auto coord = vtkSmartPointer<vtkCoordinate>::New();
    coord->SetCoordinateSystemToWorld();
    coord->SetValue(p.x(), p.y(), p.z());
    const double* display = coord->GetComputedDoubleDisplayValue(m_impl->renderer);
    const int* size = m_impl->window->GetSize();
    return QPointF(display[0], double(size[1]) - 1.0 - display[1]);
}

void CurvatureView::renderNow() {
    m_impl->renderer->ResetCameraClippingRange();
    m_impl->window->Render();
}

QImage CurvatureView::grabFrame() {
    renderNow();
    return m_impl->widget->grabFramebuffer();
}

}  // namespace qs::ui
