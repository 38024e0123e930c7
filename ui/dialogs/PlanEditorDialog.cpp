#include "ui/dialogs/PlanEditorDialog.h"

#include "core/common/Error.h"
#include "ui/dialogs/PlanGeneratorDialog.h"

#include <QComboBox>
#include <QDialogButtonBox>
#include <QFileDialog>
#include <QHBoxLayout>
#include <QHeaderView>
#include <QLabel>
#include <QLineEdit>
#include <QPushButton>
#include <QTableWidget>
#include <QVBoxLayout>

#include <algorithm>
#include <cmath>

namespace qs::ui {

namespace {

struct ColumnInfo {
    const char* title;
    const char* tip;
};

const ColumnInfo kColumns[PlanEditorDialog::ColumnCount] = {
    {"Name", "Pass name (free text)"},
    {"Rotation [deg]", "Rotary axis position during the pass"},
    {"Axis", "Linear axis that sweeps (e.g. X)"},
    {"Start [mm]", "Sweep start position"},
    {"End [mm]", "Sweep end position (below the start: sweeps backwards)"},
    {"Mode", "Step and shoot (stop at each position) or continuous (constant velocity)"},
    {"Step [mm]", "Step-and-shoot spacing between scanlines, > 0"},
    {"Velocity [mm/s]", "Continuous-mode sweep velocity, > 0"},
    {"Spacing [mm]", "Continuous-mode capture spacing, > 0"},
    {"Sensors", "Sensor indices, e.g. 0, 1"},
    {"Mesh columns", "Grid columns of the mesh; 0 = the sensor's points per line"},
    {"Gap factor", "> 1: neighbours farther apart than this x spacing leave a gap"},
    {"Fill gaps [knots]", "Close gaps up to this many knots by interpolation; 0 = off"},
};

QString num(double v) { return QString::number(v, 'g', 10); }

}  // namespace

PlanEditorDialog::PlanEditorDialog(const ScanPlan& initial, QWidget* parent) : QDialog(parent) {
    setWindowTitle(tr("Scan plan"));
    resize(1180, 520);
    auto* layout = new QVBoxLayout(this);
    auto* top = new QHBoxLayout;
    top->addWidget(new QLabel(tr("Plan name"), this));
    m_name = new QLineEdit(this);
    m_name->setToolTip(tr("Name stored in the plan and the session journal"));
    top->addWidget(m_name, 1);
    layout->addLayout(top);

    m_table = new QTableWidget(0, ColumnCount, this);
    for (int c = 0; c < ColumnCount; ++c) {
        auto* h = new QTableWidgetItem(tr(kColumns[c].title));
        h->setToolTip(tr(kColumns[c].tip));
        m_table->setHorizontalHeaderItem(c, h);
    }
    m_table->horizontalHeader()->setSectionResizeMode(QHeaderView::ResizeToContents);
    m_table->setSelectionBehavior(QAbstractItemView::SelectRows);
    m_table->setToolTip(tr("One row per pass; double-click a cell to edit it"));
    layout->addWidget(m_table, 1);

    m_error = new QLabel(this);
    m_error->setObjectName(QStringLiteral("planError"));
    m_error->setWordWrap(true);
    m_error->setStyleSheet(QStringLiteral("color: #b00000; font-weight: bold;"));
    m_error->setTextInteractionFlags(Qt::TextSelectableByMouse);
    layout->addWidget(m_error);

    auto* row = new QHBoxLayout;
    auto button = [&](const QString& text, const QString& tip) {
        auto* b = new QPushButton(text, this);
        b->setToolTip(tip);
        b->setAutoDefault(false);
        row->addWidget(b);
        return b;
    };
    QPushButton* add = button(tr("&Add pass"), tr("Append a copy of the selected (or last) pass"));
    QPushButton* remove = button(tr("&Remove pass"), tr("Delete the selected passes"));
    QPushButton* gen = button(tr("&Generate..."), tr("Replace the passes by N rotations of a sweep (generateScanPlan)"));
    QPushButton* load = button(tr("&Load..."), tr("Load a plan JSON file"));
    QPushButton* save = button(tr("Sa&ve..."), tr("Save the plan as JSON (only a valid plan is saved)"));
    row->addStretch(1);
    auto* box = new QDialogButtonBox(QDialogButtonBox::Ok | QDialogButtonBox::Cancel, this);
    box->button(QDialogButtonBox::Ok)->setToolTip(tr("Use this plan for the next Start"));
    row->addWidget(box);
    layout->addLayout(row);

    connect(box, &QDialogButtonBox::accepted, this, &PlanEditorDialog::accept);
    connect(box, &QDialogButtonBox::rejected, this, &QDialog::reject);
    connect(add, &QPushButton::clicked, this, [this] {
        const int sel = m_table->currentRow() >= 0 ? m_table->currentRow() : m_table->rowCount() - 1;
        PassPlan p = sel >= 0 ? m_rows[std::size_t(sel)] : PassPlan{};
        if (const auto current = plan(); current && sel >= 0) p = current->passes[std::size_t(sel)];
        p.name = "pass" + std::to_string(m_table->rowCount());
        addRow(p);
    });
    connect(remove, &QPushButton::clicked, this, [this] {
        std::vector<int> rows;
        for (const QModelIndex& i : m_table->selectionModel()->selectedRows()) rows.push_back(i.row());
        if (rows.empty() && m_table->currentRow() >= 0) rows.push_back(m_table->currentRow());
        std::sort(rows.rbegin(), rows.rend());
        for (int r : rows) {
            m_table->removeRow(r);
            m_rows.erase(m_rows.begin() + r);
        }
    });
    connect(gen, &QPushButton::clicked, this, [this] {
        PlanGeneratorParams seed;
        if (const auto current = plan()) {
            const PassPlan& first = current->passes.front();
            seed.rotations = int(current->passes.size());
            seed.firstRotationDeg = first.rotationDeg;
            seed.rotationStepDeg = current->passes.size() > 1 ? current->passes[1].rotationDeg - first.rotationDeg : 45.0;
            seed.sweepAxis = first.sweepAxis;
            seed.startMm = first.startMm;
            seed.endMm = first.endMm;
            seed.stepMm = first.mode == SweepMode::StepAndShoot ? first.stepMm : first.captureSpacingMm;
            seed.mode = first.mode;
            seed.velocityMmS = first.velocityMmS;
            seed.sensors = first.sensors;
            seed.mesher = first.mesher;
        }
        PlanGeneratorDialog dialog(seed, this);
        if (dialog.exec() == QDialog::Accepted) generate(dialog.params());
    });
    connect(load, &QPushButton::clicked, this, [this] {
        const QString path = QFileDialog::getOpenFileName(this, tr("Load scan plan"), QString(), tr("Plan JSON (*.json)"));
        if (!path.isEmpty()) loadFile(path);
    });
    connect(save, &QPushButton::clicked, this, [this] {
        const QString path = QFileDialog::getSaveFileName(this, tr("Save scan plan"), QStringLiteral("plan.json"),
                                                          tr("Plan JSON (*.json)"));
        if (!path.isEmpty()) saveFile(path);
    });
    setPlan(initial);
}

void PlanEditorDialog::setPlan(const ScanPlan& plan) {
    m_table->setRowCount(0);
    m_rows.clear();
    m_name->setText(QString::fromStdString(plan.name));
    for (const PassPlan& p : plan.passes) addRow(p);
    showError(QString());
}

void PlanEditorDialog::addRow(const PassPlan& p) {
    const int r = m_table->rowCount();
    m_table->insertRow(r);
    m_rows.push_back(p);
    const QString texts[ColumnCount] = {QString::fromStdString(p.name),
                                        num(p.rotationDeg),
                                        QString::fromStdString(p.sweepAxis),
                                        num(p.startMm),
                                        num(p.endMm),
                                        QString(),
                                        num(p.stepMm),
                                        num(p.velocityMmS),
                                        num(p.captureSpacingMm),
                                        formatSensorList(p.sensors),
                                        QString::number(p.mesher.cols),
                                        num(p.mesher.maxGapFactor),
                                        QString::number(p.mesher.fillGapsKnots)};
    for (int c = 0; c < ColumnCount; ++c) {
        if (c == Mode) continue;
        auto* item = new QTableWidgetItem(texts[c]);
        item->setToolTip(tr(kColumns[c].tip));
        m_table->setItem(r, c, item);
    }
    auto* mode = new QComboBox(m_table);
    mode->addItem(tr("step and shoot"), int(SweepMode::StepAndShoot));
    mode->addItem(tr("continuous"), int(SweepMode::Continuous));
    mode->setCurrentIndex(p.mode == SweepMode::Continuous ? 1 : 0);
    mode->setToolTip(tr(kColumns[Mode].tip));
    m_table->setCellWidget(r, Mode, mode);
}

void PlanEditorDialog::setCell(int row, Column column, const QString& text) {
    if (row < 0 || row >= m_table->rowCount()) return;
    if (column == Mode) {
        if (auto* combo = qobject_cast<QComboBox*>(m_table->cellWidget(row, Mode)))
            combo->setCurrentIndex(text.startsWith(QLatin1String("cont")) ? 1 : 0);
        return;
    }
    if (QTableWidgetItem* item = m_table->item(row, column)) item->setText(text);
}

std::optional<ScanPlan> PlanEditorDialog::plan() {
    ScanPlan out;
    out.name = m_name->text().trimmed().toStdString();
    if (out.name.empty()) out.name = "plan";
    for (int r = 0; r < m_table->rowCount(); ++r)
        for (int c = 0; c < ColumnCount; ++c)
            if (QTableWidgetItem* item = m_table->item(r, c)) item->setBackground(QBrush());
    for (int r = 0; r < m_table->rowCount(); ++r) {
        PassPlan p = m_rows[std::size_t(r)];
        auto text = [&](Column c) { return m_table->item(r, c) ? m_table->item(r, c)->text().trimmed() : QString(); };
        QString bad;
        Column badColumn = Name;
        auto number = [&](Column c) {
            bool ok = false;
            const double v = text(c).toDouble(&ok);
            if ((!ok || !std::isfinite(v)) && bad.isEmpty()) {
                bad = tr("pass %1 (row %2), %3: '%4' is not a number").arg(r).arg(r + 1).arg(tr(kColumns[c].title), text(c));
                badColumn = c;
            }
            return v;
        };
        auto integer = [&](Column c) {
            bool ok = false;
            const int v = text(c).toInt(&ok);
            if (!ok && bad.isEmpty()) {
                bad = tr("pass %1 (row %2), %3: '%4' is not an integer").arg(r).arg(r + 1).arg(tr(kColumns[c].title), text(c));
                badColumn = c;
            }
            return v;
        };
        p.name = text(Name).toStdString();
        p.rotationDeg = number(Rotation);
        p.sweepAxis = text(Axis).toStdString();
        p.startMm = number(Start);
        p.endMm = number(End);
        if (auto* combo = qobject_cast<QComboBox*>(m_table->cellWidget(r, Mode))) p.mode = SweepMode(combo->currentData().toInt());
        p.stepMm = number(Step);
        p.velocityMmS = number(Velocity);
        p.captureSpacingMm = number(Spacing);
        try {
            p.sensors = parseSensorList(text(Sensors));
        } catch (const InvalidArgument& e) {
            if (bad.isEmpty()) {
                bad = tr("pass %1 (row %2), %3").arg(r).arg(r + 1).arg(QString::fromStdString(e.what()));
                badColumn = Sensors;
            }
        }
        p.mesher.cols = integer(MesherCols);
        p.mesher.maxGapFactor = number(GapFactor);
        p.mesher.fillGapsKnots = integer(FillGaps);
        if (!bad.isEmpty()) {
            if (QTableWidgetItem* item = m_table->item(r, badColumn)) {
                item->setBackground(QColor(255, 200, 200));
                m_table->setCurrentItem(item);
            }
            showError(bad);
            return std::nullopt;
        }
        out.passes.push_back(std::move(p));
    }
    try {
        validateScanPlan(out);
    } catch (const Error& e) {
        showError(tr("Invalid plan: %1").arg(QString::fromStdString(e.what())));
        return std::nullopt;
    }
    showError(QString());
    return out;
}

QString PlanEditorDialog::errorText() const { return m_error->text(); }

void PlanEditorDialog::showError(const QString& message) { m_error->setText(message); }

bool PlanEditorDialog::generate(const PlanGeneratorParams& params) {
    // What the generator has no parameter for (held axes, laser) comes from the current first pass.
    const std::optional<PassPlan> first = m_rows.empty() ? std::nullopt : std::optional<PassPlan>(m_rows.front());
    try {
        ScanPlan generated = generateScanPlan(params);
        if (first)
            for (PassPlan& p : generated.passes) {
                p.fixedAxesMm = first->fixedAxesMm;
                p.laser = first->laser;
            }
        setPlan(generated);
        return true;
    } catch (const Error& e) {
        showError(tr("Cannot generate the plan: %1").arg(QString::fromStdString(e.what())));
        return false;
    }
}

bool PlanEditorDialog::loadFile(const QString& path) {
    try {
        setPlan(loadScanPlan(path.toStdString()));
        return true;
    } catch (const std::exception& e) {
        showError(tr("Cannot load the plan: %1").arg(QString::fromStdString(e.what())));
        return false;
    }
}

bool PlanEditorDialog::saveFile(const QString& path) {
    const std::optional<ScanPlan> p = plan();
    if (!p) return false;
    try {
        saveScanPlan(path.toStdString(), *p);
        return true;
    } catch (const std::exception& e) {
        showError(tr("Cannot save the plan: %1").arg(QString::fromStdString(e.what())));
        return false;
    }
}

void PlanEditorDialog::accept() {
    if (plan()) QDialog::accept();
}

}  // namespace qs::ui
