#pragma once
/// \file CurvatureInspector.h
/// Curvature inspection after a scan: a CurvatureView plus its controls: mesh, source (mesh
/// quadric or NURBS surface), quantity (K, H, k1, k2, shape index, curvedness), range (auto from
/// the 2-98 % quantiles, editable, symmetric about 0), clamping, histogram, and the probe
/// (click a point, read coordinates, normal, K, H, k1, k2; list; CSV export). Curvature is
/// computed on a worker; the window stays responsive. No VTK in this header or its source.

#include "core/session/ScanSession.h"
#include "ui/models/CurvatureModel.h"

#include <QImage>
#include <QWidget>

#include <memory>
#include <utility>
#include <vector>

class QCheckBox;
class QComboBox;
class QDoubleSpinBox;
class QLabel;
class QPushButton;
class QTableWidget;

namespace qs::ui {

class CurvatureView;
class HistogramWidget;
class TaskProgressDialog;

class CurvatureInspector : public QWidget {
    Q_OBJECT
public:
    explicit CurvatureInspector(QWidget* parent = nullptr);
    ~CurvatureInspector() override;

    /// The meshes of a finished session; the one with the most valid knots is inspected.
    void setMeshes(std::vector<SessionMesh> meshes);
    /// Inspects one grid directly (tests, files).
    void setGrid(QuadGrid grid, const QString& label);
    void clear();

    void setQuantity(CurvatureQuantity q);
    void setSource(CurvatureSource s);
    void setRange(double lo, double hi);
    void setSymmetric(bool on);
    void setClamp(bool on);
    /// Recomputes the range from the 2-98 % quantiles of the shown values.
    void autoRange();
    /// Principal-direction glyphs on the view (CurvatureModel::directionGlyphs of the source shown).
    void setDirectionsVisible(bool on);
    bool directionsVisible() const;
    /// The glyphs currently drawn (empty when hidden).
    const DirectionGlyphs& glyphs() const noexcept { return m_glyphs; }
    /// Cancels a running computation (what the progress dialog's Cancel does): the view keeps
    /// the previous state, the status says "cancelled", computeCancelled() is emitted.
    void cancelCompute();

    CurvatureQuantity quantity() const;
    CurvatureSource source() const;
    std::pair<double, double> range() const;
    bool clampEnabled() const;
    bool symmetricEnabled() const;
    std::shared_ptr<const CurvatureModel> model() const { return m_model; }
    bool computing() const noexcept { return m_computing; }

    /// Probes at a picked point (what a click in probe mode does) and lists it.
    ProbeSample probeAt(const Eigen::Vector3d& pickMm);
    const std::vector<ProbeSample>& probes() const noexcept { return m_probes; }
    /// Writes the probe list as CSV (probesToCsv); false when the file cannot be written.
    bool exportProbes(const QString& path) const;

    CurvatureView* view() const { return m_view; }
    HistogramWidget* histogram() const { return m_histogram; }
    /// The 3D view's frame (with legend).
    QImage grabView();

signals:
    /// A computation finished (model() is set, or null when it failed: see the status text).
    void modelReady();
    /// A computation was cancelled.
    void computeCancelled();
    void probeAdded(const qs::ui::ProbeSample& probe);

private:
    void buildPanel();
    void compute(int meshIndex);
    void refresh();
    void addProbeRow(const ProbeSample& p);
    void updateGlyphs();

    CurvatureView* m_view = nullptr;
    HistogramWidget* m_histogram = nullptr;
    QComboBox* m_mesh = nullptr;
    QComboBox* m_source = nullptr;
    QComboBox* m_quantity = nullptr;
    QDoubleSpinBox* m_min = nullptr;
    QDoubleSpinBox* m_max = nullptr;
    QCheckBox* m_symmetric = nullptr;
    QCheckBox* m_clamp = nullptr;
    QCheckBox* m_directions = nullptr;
    QPushButton* m_probeButton = nullptr;
    QTableWidget* m_probeTable = nullptr;
    QLabel* m_status = nullptr;

    std::vector<SessionMesh> m_meshes;
    std::shared_ptr<const CurvatureModel> m_model;
    std::vector<ProbeSample> m_probes;
    DirectionGlyphs m_glyphs;
    TaskProgressDialog* m_task = nullptr;
    int m_generation = 0;
    bool m_computing = false;
    bool m_updating = false;
};

}  // namespace qs::ui
