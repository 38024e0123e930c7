#include "ui/dialogs/PlanGeneratorDialog.h"

#include "core/common/Error.h"

#include <QComboBox>
#include <QDialogButtonBox>
#include <QDoubleSpinBox>
#include <QFormLayout>
#include <QLineEdit>
#include <QSpinBox>
#include <QStringList>

namespace qs::ui {

std::vector<int> parseSensorList(const QString& text) {
    std::vector<int> out;
    const QStringList parts = text.split(QLatin1Char(','), Qt::SkipEmptyParts);
    for (const QString& part : parts) {
        bool ok = false;
        const int v = part.trimmed().toInt(&ok);
        if (!ok || v < 0)
            throw InvalidArgument("sensors: '" + part.trimmed().toStdString() +
                                  "' is not a sensor index (non-negative integers separated by commas, e.g. 0, 1)");
        out.push_back(v);
    }
    return out;
}

QString formatSensorList(const std::vector<int>& sensors) {
    QStringList parts;
    for (int s : sensors) parts << QString::number(s);
    return parts.join(QStringLiteral(", "));
}

PlanGeneratorDialog::PlanGeneratorDialog(const PlanGeneratorParams& initial, QWidget* parent)
    : QDialog(parent), m_initial(initial) {
    setWindowTitle(tr("Generate a scan plan"));
    auto* form = new QFormLayout(this);
    auto spin = [this](double lo, double hi, double value, int decimals, const QString& suffix, const QString& tip) {
        auto* s = new QDoubleSpinBox(this);
        s->setRange(lo, hi);
        s->setDecimals(decimals);
        s->setValue(value);
        s->setSuffix(suffix);
        s->setToolTip(tip);
        return s;
    };
    m_count = new QSpinBox(this);
    m_count->setRange(1, 360);
    m_count->setValue(initial.rotations);
    m_count->setToolTip(tr("Number of passes (one per rotation)"));
    m_firstRotation = spin(-360, 360, initial.firstRotationDeg, 2, tr(" deg"), tr("Rotary axis position of the first pass"));
    m_rotationStep = spin(-360, 360, initial.rotationStepDeg, 2, tr(" deg"), tr("Rotation between consecutive passes"));
    m_axis = new QLineEdit(QString::fromStdString(initial.sweepAxis), this);
    m_axis->setToolTip(tr("Linear stage axis that sweeps the part past the sensors"));
    m_start = spin(-1e4, 1e4, initial.startMm, 3, tr(" mm"), tr("Sweep start position"));
    m_end = spin(-1e4, 1e4, initial.endMm, 3, tr(" mm"), tr("Sweep end position (may be below the start)"));
    m_spacing = spin(0.001, 1e3, initial.stepMm, 3, tr(" mm"), tr("Distance between scanlines"));
    m_mode = new QComboBox(this);
    m_mode->addItem(tr("Step and shoot"), int(SweepMode::StepAndShoot));
    m_mode->addItem(tr("Continuous"), int(SweepMode::Continuous));
    m_mode->setCurrentIndex(initial.mode == SweepMode::Continuous ? 1 : 0);
    m_mode->setToolTip(tr("Step and shoot: stop at each position; continuous: constant velocity"));
    m_velocity = spin(0.001, 1e4, initial.velocityMmS, 3, tr(" mm/s"), tr("Sweep velocity in continuous mode"));
    m_sensors = new QLineEdit(formatSensorList(initial.sensors), this);
    m_sensors->setToolTip(tr("Sensor indices used by every pass, e.g. 0, 1"));
    form->addRow(tr("Passes"), m_count);
    form->addRow(tr("First rotation"), m_firstRotation);
    form->addRow(tr("Rotation step"), m_rotationStep);
    form->addRow(tr("Sweep axis"), m_axis);
    form->addRow(tr("Sweep start"), m_start);
    form->addRow(tr("Sweep end"), m_end);
    form->addRow(tr("Spacing"), m_spacing);
    form->addRow(tr("Mode"), m_mode);
    form->addRow(tr("Velocity"), m_velocity);
    form->addRow(tr("Sensors"), m_sensors);
    auto* buttons = new QDialogButtonBox(QDialogButtonBox::Ok | QDialogButtonBox::Cancel, this);
    connect(buttons, &QDialogButtonBox::accepted, this, &QDialog::accept);
    connect(buttons, &QDialogButtonBox::rejected, this, &QDialog::reject);
    form->addRow(buttons);
}

PlanGeneratorParams PlanGeneratorDialog::params() const {
    PlanGeneratorParams p = m_initial;
    p.rotations = m_count->value();
    p.firstRotationDeg = m_firstRotation->value();
    p.rotationStepDeg = m_rotationStep->value();
    p.sweepAxis = m_axis->text().trimmed().toStdString();
    p.startMm = m_start->value();
    p.endMm = m_end->value();
    p.stepMm = m_spacing->value();
    p.mode = SweepMode(m_mode->currentData().toInt());
    p.velocityMmS = m_velocity->value();
    try {
        p.sensors = parseSensorList(m_sensors->text());
    } catch (const InvalidArgument&) {
        p.sensors.clear();
    }
    return p;
}

}  // namespace qs::ui
