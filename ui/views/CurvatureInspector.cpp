#include "ui/views/CurvatureInspector.h"

#include "ui/views/CurvatureView.h"
#include "ui/widgets/HistogramWidget.h"
#include "ui/widgets/TaskProgressDialog.h"

#include <QCheckBox>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QFile>
#include <QFileDialog>
#include <QFormLayout>
#include <QHBoxLayout>
#include <QHeaderView>
#include <QLabel>
#include <QPushButton>
#include <QTableWidget>
#include <QVBoxLayout>
#include <QPointer>

#include <cmath>

namespace qs::ui {

CurvatureInspector::CurvatureInspector(QWidget* parent) : QWidget(parent) {
    auto* layout = new QHBoxLayout(this);
    layout->setContentsMargins(0, 0, 0, 0);
    m_view = new CurvatureView(this);
    layout->addWidget(m_view, 1);
    buildPanel();
    connect(m_view, &CurvatureView::pointPicked, this, [this](const Eigen::Vector3d& p) { probeAt(p); });
}

CurvatureInspector::~CurvatureInspector() = default;

void CurvatureInspector::buildPanel() {
    auto* panel = new QWidget(this);
    panel->setFixedWidth(330);
    auto* v = new QVBoxLayout(panel);
    auto* form = new QFormLayout;
    m_mesh = new QComboBox(panel);
    m_mesh->setToolTip(tr("Mesh (pass / sensor) to inspect"));
    m_source = new QComboBox(panel);
    m_source->addItem(tr("Mesh (local quadric)"), int(CurvatureSource::Mesh));
    m_source->addItem(tr("NURBS surface"), int(CurvatureSource::Surface));
    m_source->setToolTip(tr("Curvature of the raw quad mesh or of the fitted least-squares NURBS surface"));
    m_quantity = new QComboBox(panel);
    for (auto q : {CurvatureQuantity::Gaussian, CurvatureQuantity::Mean, CurvatureQuantity::K1, CurvatureQuantity::K2,
                   CurvatureQuantity::ShapeIndex, CurvatureQuantity::Curvedness})
        m_quantity->addItem(QString::fromLatin1(curvatureQuantityName(q)), int(q));
    auto makeSpin = [&](const QString& tip) {
        auto* s = new QDoubleSpinBox(panel);
        s->setDecimals(7);
        s->setRange(-1e3, 1e3);
        s->setSingleStep(1e-4);
        s->setToolTip(tip);
        s->setKeyboardTracking(false);
        return s;
    };
    m_min = makeSpin(tr("Lower end of the colour range"));
    m_max = makeSpin(tr("Upper end of the colour range"));
    m_symmetric = new QCheckBox(tr("Symmetric about 0"), panel);
    m_clamp = new QCheckBox(tr("Clamp values outside the range"), panel);
    m_clamp->setChecked(true);
    m_clamp->setToolTip(tr("Off: values outside the range are drawn grey"));
    m_directions = new QCheckBox(tr("Principal &directions"), panel);
    m_directions->setObjectName(QStringLiteral("principalDirections"));
    m_directions->setToolTip(tr("Short segments along the principal directions at a subsample of the knots: "
                                "white along k1 (larger curvature), magenta along k2"));
    auto* autoButton = new QPushButton(tr("&Auto range"), panel);
    autoButton->setToolTip(tr("2 % to 98 % quantiles of the shown values"));
    form->addRow(tr("Mesh"), m_mesh);
    form->addRow(tr("Source"), m_source);
    form->addRow(tr("Quantity"), m_quantity);
    form->addRow(tr("Min"), m_min);
    form->addRow(tr("Max"), m_max);
    v->addLayout(form);
    v->addWidget(m_symmetric);
    v->addWidget(m_clamp);
    v->addWidget(m_directions);
    v->addWidget(autoButton);
    m_histogram = new HistogramWidget(panel);
    v->addWidget(m_histogram);
    m_probeButton = new QPushButton(tr("&Probe (click a point)"), panel);
    m_probeButton->setCheckable(true);
    m_probeButton->setShortcut(QKeySequence(Qt::Key_P));
    m_probeButton->setToolTip(tr("When on, a click on the surface reads its curvature (P)"));
    v->addWidget(m_probeButton);
    m_probeTable = new QTableWidget(0, 8, panel);
    m_probeTable->setHorizontalHeaderLabels({tr("x"), tr("y"), tr("z"), tr("K"), tr("H"), tr("k1"), tr("k2"), tr("via")});
    m_probeTable->horizontalHeader()->setSectionResizeMode(QHeaderView::ResizeToContents);
    m_probeTable->setEditTriggers(QAbstractItemView::NoEditTriggers);
    v->addWidget(m_probeTable, 1);
    auto* row = new QHBoxLayout;
    auto* exportButton = new QPushButton(tr("Export CSV..."), panel);
    auto* clearButton = new QPushButton(tr("Clear"), panel);
    row->addWidget(exportButton);
    row->addWidget(clearButton);
    v->addLayout(row);
    m_status = new QLabel(tr("No scan yet"), panel);
    m_status->setWordWrap(true);
    v->addWidget(m_status);
    layout()->addWidget(panel);

    connect(m_mesh, QOverload<int>::of(&QComboBox::currentIndexChanged), this, [this](int i) {
        if (!m_updating) compute(i);
    });
    auto onChange = [this] { if (!m_updating) autoRange(); };
    connect(m_source, QOverload<int>::of(&QComboBox::currentIndexChanged), this, onChange);
    connect(m_quantity, QOverload<int>::of(&QComboBox::currentIndexChanged), this, onChange);
    connect(m_symmetric, &QCheckBox::toggled, this, [this] { if (!m_updating) setRange(m_min->value(), m_max->value()); });
    connect(m_min, QOverload<double>::of(&QDoubleSpinBox::valueChanged), this, [this] { if (!m_updating) refresh(); });
    connect(m_max, QOverload<double>::of(&QDoubleSpinBox::valueChanged), this, [this] { if (!m_updating) refresh(); });
    connect(m_clamp, &QCheckBox::toggled, this, [this] { if (!m_updating) refresh(); });
    connect(m_directions, &QCheckBox::toggled, this, [this] {
        if (m_updating) return;
        updateGlyphs();
        m_view->renderNow();
    });
    m_mesh->setToolTip(tr("Mesh (pass / sensor) to inspect"));
    m_quantity->setToolTip(tr("Curvature quantity shown: Gaussian K, mean H, principal k1 >= k2, shape index, curvedness"));
    m_symmetric->setToolTip(tr("Make the range symmetric about zero (|min| = |max|)"));
    m_histogram->setToolTip(tr("Distribution of the shown values over the colour range"));
    m_probeTable->setToolTip(tr("Probed points: coordinates (mm), K, H, k1, k2 and whether read on the surface or the mesh"));
    exportButton->setToolTip(tr("Save the probed points as CSV"));
    clearButton->setToolTip(tr("Remove every probed point"));
    connect(autoButton, &QPushButton::clicked, this, &CurvatureInspector::autoRange);
    connect(m_probeButton, &QPushButton::toggled, m_view, &CurvatureView::setProbeMode);
    connect(clearButton, &QPushButton::clicked, this, [this] {
        m_probes.clear();
        m_probeTable->setRowCount(0);
        m_view->setMarkers({});
        m_view->renderNow();
    });
    connect(exportButton, &QPushButton::clicked, this, [this] {
        const QString path = QFileDialog::getSaveFileName(this, tr("Export probes"), QString(), tr("CSV (*.csv)"));
        if (!path.isEmpty() && !exportProbes(path)) m_status->setText(tr("Cannot write %1").arg(path));
    });
}

void CurvatureInspector::setMeshes(std::vector<SessionMesh> meshes) {
    m_meshes = std::move(meshes);
    m_updating = true;
    m_mesh->clear();
    int best = -1;
    std::size_t bestValid = 0;
    for (std::size_t i = 0; i < m_meshes.size(); ++i) {
        const std::size_t valid = m_meshes[i].grid.validCount();
        m_mesh->addItem(tr("pass %1 / sensor %2 (%3 knots)").arg(m_meshes[i].pass).arg(m_meshes[i].sensor).arg(valid));
        if (valid > bestValid) bestValid = valid, best = int(i);
    }
    m_mesh->setCurrentIndex(best);
    m_updating = false;
    compute(best);
}

void CurvatureInspector::setGrid(QuadGrid grid, const QString& label) {
    SessionMesh m;
    m.grid = std::move(grid);
    std::vector<SessionMesh> v;
    v.push_back(std::move(m));
    setMeshes(std::move(v));
    m_updating = true;
    m_mesh->setItemText(0, label);
    m_updating = false;
}

void CurvatureInspector::clear() {
    ++m_generation;
    if (m_task) m_task->cancelTask();
    m_task = nullptr;
    m_computing = false;
    m_glyphs = {};
    m_meshes.clear();
    m_model.reset();
    m_updating = true;
    m_mesh->clear();
    m_updating = false;
    m_probes.clear();
    m_probeTable->setRowCount(0);
    m_view->clear();
    m_status->setText(tr("Scanning..."));
}

void CurvatureInspector::compute(int meshIndex) {
    if (meshIndex < 0 || meshIndex >= int(m_meshes.size())) return;
    const int generation = ++m_generation;
    if (m_task) m_task->cancelTask();  // its result is dropped (older generation)
    m_computing = true;
    m_status->setText(tr("Computing curvature and fitting the surface..."));
    QuadGrid grid = m_meshes[std::size_t(meshIndex)].grid;
    auto result = std::make_shared<std::shared_ptr<const CurvatureModel>>();
    QPointer<CurvatureInspector> self(this);
    m_task = TaskProgressDialog::run(
        window(), tr("Computing curvature and fitting the surface..."),
        [grid = std::move(grid), result](ProgressSink& sink) mutable {
            CurvatureModel::Params params;
            params.mesh.threads = 0;
            *result = CurvatureModel::compute(std::move(grid), params, &sink);
        },
        [self, generation, result](TaskProgressDialog::Outcome outcome, const QString& error) {
            if (!self || generation != self->m_generation) return;  // a newer request replaced this one
            self->m_task = nullptr;
            self->m_computing = false;
            if (outcome == TaskProgressDialog::Outcome::Cancelled) {
                self->m_status->setText(tr("Curvature computation cancelled"));
                emit self->computeCancelled();
                return;
            }
            self->m_model = outcome == TaskProgressDialog::Outcome::Finished ? *result : nullptr;
            if (self->m_model) {
                self->m_view->setGrid(self->m_model->grid());
                self->m_status->setText(QString::fromStdString(self->m_model->surfaceMessage()));
                self->autoRange();
            } else {
                self->m_status->setText(tr("Curvature failed: %1").arg(error));
            }
            emit self->modelReady();
        });
}

void CurvatureInspector::cancelCompute() {
    if (m_task) m_task->cancelTask();
}

void CurvatureInspector::setDirectionsVisible(bool on) { m_directions->setChecked(on); }
bool CurvatureInspector::directionsVisible() const { return m_directions->isChecked(); }

void CurvatureInspector::updateGlyphs() {
    m_glyphs = m_model && m_directions->isChecked() ? m_model->directionGlyphs(source()) : DirectionGlyphs{};
    m_view->setDirectionGlyphs(m_glyphs.points, m_glyphs.dir1, m_glyphs.dir2, m_glyphs.normals, m_glyphs.lengthMm);
}

CurvatureQuantity CurvatureInspector::quantity() const { return CurvatureQuantity(m_quantity->currentData().toInt()); }
CurvatureSource CurvatureInspector::source() const { return CurvatureSource(m_source->currentData().toInt()); }
std::pair<double, double> CurvatureInspector::range() const { return {m_min->value(), m_max->value()}; }

void CurvatureInspector::setQuantity(CurvatureQuantity q) { m_quantity->setCurrentIndex(m_quantity->findData(int(q))); }
void CurvatureInspector::setSource(CurvatureSource s) { m_source->setCurrentIndex(m_source->findData(int(s))); }
bool CurvatureInspector::clampEnabled() const { return m_clamp->isChecked(); }
bool CurvatureInspector::symmetricEnabled() const { return m_symmetric->isChecked(); }
void CurvatureInspector::setClamp(bool on) { m_clamp->setChecked(on); }
void CurvatureInspector::setSymmetric(bool on) { m_symmetric->setChecked(on); }

void CurvatureInspector::setRange(double lo, double hi) {
    if (m_symmetric->isChecked()) {
        const double m = std::max(std::abs(lo), std::abs(hi));
        lo = -m;
        hi = m;
    }
    if (!(hi > lo)) hi = lo + 1e-7;
    m_updating = true;
    // Spin boxes hold 7 decimals; K of a 25 mm sphere is 1.6e-3, so keep the exact range too.
    m_min->setValue(lo);
    m_max->setValue(hi);
    m_updating = false;
    refresh();
}

void CurvatureInspector::autoRange() {
    if (!m_model) return;
    const auto [lo, hi] = m_model->robustRange(quantity(), source());
    setRange(lo, hi);
}

void CurvatureInspector::refresh() {
    if (!m_model) return;
    const CurvatureQuantity q = quantity();
    const double lo = m_min->value(), hi = m_max->value();
    const QString unit = QString::fromLatin1(curvatureQuantityUnit(q));
    const QString title = QString::fromLatin1(curvatureQuantityName(q)) + (unit.isEmpty() ? QString() : QStringLiteral(" [%1]").arg(unit));
    m_view->setValues(m_model->values(q, source()), lo, hi, m_clamp->isChecked(), title);
    m_histogram->setHistogram(m_model->histogram(q, source(), lo, hi, 40), lo, hi, unit);
    updateGlyphs();
    m_view->renderNow();
}

ProbeSample CurvatureInspector::probeAt(const Eigen::Vector3d& pick) {
    if (!m_model) return {};
    const ProbeSample p = m_model->probe(pick);
    if (!p.valid) return p;
    m_probes.push_back(p);
    addProbeRow(p);
    std::vector<Eigen::Vector3d> pts;
    for (const auto& s : m_probes) pts.push_back(s.pointMm);
    m_view->setMarkers(pts);
    m_view->renderNow();
    emit probeAdded(p);
    return p;
}

void CurvatureInspector::addProbeRow(const ProbeSample& p) {
    const int row = m_probeTable->rowCount();
    m_probeTable->insertRow(row);
    const double values[7] = {p.pointMm.x(), p.pointMm.y(), p.pointMm.z(), p.gaussian, p.mean, p.k1, p.k2};
    for (int c = 0; c < 7; ++c)
        m_probeTable->setItem(row, c, new QTableWidgetItem(QString::number(values[c], 'g', c < 3 ? 6 : 4)));
    m_probeTable->setItem(row, 7, new QTableWidgetItem(QString::fromStdString(p.source)));
    m_probeTable->item(row, 0)->setToolTip(tr("normal %1, %2, %3; %4 mm from the click")
                                               .arg(p.normal.x(), 0, 'f', 3).arg(p.normal.y(), 0, 'f', 3)
                                               .arg(p.normal.z(), 0, 'f', 3).arg(p.distanceMm, 0, 'g', 3));
    m_probeTable->scrollToBottom();
}

bool CurvatureInspector::exportProbes(const QString& path) const {
    QFile f(path);
    if (!f.open(QIODevice::WriteOnly | QIODevice::Truncate)) return false;
    const std::string csv = probesToCsv(m_probes);
    return f.write(csv.data(), qint64(csv.size())) == qint64(csv.size());
}

QImage CurvatureInspector::grabView() { return m_view->grabFrame(); }

}  // namespace qs::ui
