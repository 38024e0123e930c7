#include "ui/devices/StageControlsWidget.h"

#include <QDoubleSpinBox>
#include <QGridLayout>
#include <QHBoxLayout>
#include <QLabel>
#include <QPushButton>
#include <QVBoxLayout>

#include <cmath>

namespace qs::ui {

namespace {
QString yesNo(bool b) { return b ? QStringLiteral("yes") : QStringLiteral("no"); }
}  // namespace

StageControlsWidget::StageControlsWidget(QWidget* parent) : QWidget(parent) {
    auto* layout = new QVBoxLayout(this);
    layout->setContentsMargins(0, 0, 0, 0);
    m_axisBox = new QWidget(this);
    m_grid = new QGridLayout(m_axisBox);
    m_grid->setContentsMargins(0, 0, 0, 0);
    layout->addWidget(m_axisBox);

    auto* row = new QHBoxLayout();
    row->addWidget(new QLabel(tr("Step"), this));
    m_step = new QDoubleSpinBox(this);
    m_step->setObjectName(QStringLiteral("stepSize"));
    m_step->setDecimals(3);
    m_step->setRange(0.001, 100.0);
    m_step->setValue(1.0);
    m_step->setSuffix(tr(" mm|deg"));
    m_step->setToolTip(tr("Jog step of the - / + buttons, axis units (mm for X/Y, degrees for rotary axes)"));
    row->addWidget(m_step);
    m_home = new QPushButton(tr("Home"), this);
    m_home->setObjectName(QStringLiteral("home"));
    m_home->setToolTip(tr("Home all axes"));
    m_stop = new QPushButton(tr("Stop"), this);
    m_stop->setObjectName(QStringLiteral("stageStop"));
    m_stop->setToolTip(tr("Decelerating stop of all axes"));
    m_laser = new QPushButton(tr("Laser"), this);
    m_laser->setObjectName(QStringLiteral("laser"));
    m_laser->setCheckable(true);
    m_laser->setToolTip(tr("Switch the stage output \"laser\""));
    row->addWidget(m_home);
    row->addWidget(m_stop);
    row->addWidget(m_laser);
    row->addStretch(1);
    layout->addLayout(row);

    connect(m_home, &QPushButton::clicked, this, &StageControlsWidget::homeRequested);
    connect(m_stop, &QPushButton::clicked, this, &StageControlsWidget::stopRequested);
    connect(m_laser, &QPushButton::toggled, this, &StageControlsWidget::laserToggled);
    setInteractive(false);
}

void StageControlsWidget::setAxes(const std::vector<StageAxisConfig>& axes, bool hasLaser) {
    while (QLayoutItem* item = m_grid->takeAt(0)) {
        delete item->widget();
        delete item;
    }
    m_axes = axes;
    m_rows.assign(axes.size(), Row{});
    const QStringList headers{tr("Axis"), tr("Position"), tr("Homed"), tr("Moving"), tr("Fault")};
    for (int c = 0; c < headers.size(); ++c) m_grid->addWidget(new QLabel(QStringLiteral("<b>%1</b>").arg(headers[c]), m_axisBox), 0, c);
    for (std::size_t i = 0; i < axes.size(); ++i) {
        const StageAxisConfig& a = axes[i];
        const QString name = QString::fromStdString(a.name);
        const int r = int(i) + 1;
        Row& row = m_rows[i];
        m_grid->addWidget(new QLabel(name, m_axisBox), r, 0);
        row.position = new QLabel(QStringLiteral("-"), m_axisBox);
        row.position->setObjectName(QStringLiteral("position_") + name);
        row.position->setMinimumWidth(90);
        row.position->setAlignment(Qt::AlignRight | Qt::AlignVCenter);
        row.homed = new QLabel(QStringLiteral("-"), m_axisBox);
        row.homed->setObjectName(QStringLiteral("homed_") + name);
        row.moving = new QLabel(QStringLiteral("-"), m_axisBox);
        row.moving->setObjectName(QStringLiteral("moving_") + name);
        row.fault = new QLabel(QStringLiteral("-"), m_axisBox);
        row.fault->setObjectName(QStringLiteral("fault_") + name);
        m_grid->addWidget(row.position, r, 1);
        m_grid->addWidget(row.homed, r, 2);
        m_grid->addWidget(row.moving, r, 3);
        m_grid->addWidget(row.fault, r, 4);
        const QString unit = a.kind == AxisKind::Rotary ? tr("deg") : tr("mm");
        auto button = [&](const QString& text, const QString& object, const QString& tip) {
            auto* b = new QPushButton(text, m_axisBox);
            b->setObjectName(object + name);
            b->setToolTip(tip);
            b->setMaximumWidth(36);
            return b;
        };
        row.minus = button(QStringLiteral("-"), QStringLiteral("jogMinus_"), tr("Move %1 by minus one step (%2)").arg(name, unit));
        row.plus = button(QStringLiteral("+"), QStringLiteral("jogPlus_"), tr("Move %1 by plus one step (%2)").arg(name, unit));
        m_grid->addWidget(row.minus, r, 5);
        m_grid->addWidget(row.plus, r, 6);
        const int idx = int(i);
        connect(row.minus, &QPushButton::clicked, this, [this, idx] { emit jogRequested(idx, -stepSize()); });
        connect(row.plus, &QPushButton::clicked, this, [this, idx] { emit jogRequested(idx, stepSize()); });
        if (!a.wrap && std::isfinite(a.softMin) && std::isfinite(a.softMax)) {
            row.holdMinus = button(QStringLiteral("<<"), QStringLiteral("holdMinus_"),
                                   tr("Hold to move %1 towards its lower soft limit").arg(name));
            row.holdPlus = button(QStringLiteral(">>"), QStringLiteral("holdPlus_"),
                                  tr("Hold to move %1 towards its upper soft limit").arg(name));
            m_grid->addWidget(row.holdMinus, r, 7);
            m_grid->addWidget(row.holdPlus, r, 8);
            connect(row.holdMinus, &QPushButton::pressed, this, [this, idx] { emit holdJogStarted(idx, -1); });
            connect(row.holdPlus, &QPushButton::pressed, this, [this, idx] { emit holdJogStarted(idx, 1); });
            connect(row.holdMinus, &QPushButton::released, this, [this, idx] { emit holdJogEnded(idx); });
            connect(row.holdPlus, &QPushButton::released, this, [this, idx] { emit holdJogEnded(idx); });
        }
    }
    m_laser->setVisible(hasLaser);
    setInteractive(m_interactive);
}

void StageControlsWidget::setStatus(const StageStatus& status) {
    for (std::size_t i = 0; i < m_rows.size() && i < status.axes.size(); ++i) {
        const AxisStatus& s = status.axes[i];
        Row& row = m_rows[i];
        const bool rotary = m_axes[i].kind == AxisKind::Rotary;
        row.position->setText(QStringLiteral("%1 %2").arg(s.position, 0, 'f', 3).arg(rotary ? tr("deg") : tr("mm")));
        row.homed->setText(yesNo(s.homed));
        row.moving->setText(yesNo(s.moving));
        QString fault;
        if (s.alarm) fault = tr("alarm %1 %2").arg(s.alarmCode).arg(QString::fromStdString(s.alarmText));
        else if (s.stalled) fault = tr("stalled");
        else if (s.limitPlus || s.limitMinus) fault = s.limitPlus ? tr("limit +") : tr("limit -");
        row.fault->setText(fault.isEmpty() ? tr("none") : fault);
        row.fault->setStyleSheet(fault.isEmpty() ? QString() : QStringLiteral("color: #c00000;"));
    }
}

void StageControlsWidget::setInteractive(bool on) {
    m_interactive = on;
    for (Row& r : m_rows)
        for (QPushButton* b : {r.minus, r.plus, r.holdMinus, r.holdPlus})
            if (b) b->setEnabled(on);
    m_home->setEnabled(on);
    m_stop->setEnabled(on);
    m_laser->setEnabled(on);
    m_step->setEnabled(on);
}

double StageControlsWidget::stepSize() const { return m_step->value(); }
void StageControlsWidget::setStepSize(double step) { m_step->setValue(step); }

void StageControlsWidget::setLaserChecked(bool on) {
    const bool blocked = m_laser->blockSignals(true);
    m_laser->setChecked(on);
    m_laser->blockSignals(blocked);
}

QLabel* StageControlsWidget::positionLabel(int axis) const {
    return axis >= 0 && axis < int(m_rows.size()) ? m_rows[std::size_t(axis)].position : nullptr;
}

QPushButton* StageControlsWidget::jogButton(int axis, int direction) const {
    if (axis < 0 || axis >= int(m_rows.size())) return nullptr;
    return direction > 0 ? m_rows[std::size_t(axis)].plus : m_rows[std::size_t(axis)].minus;
}

}  // namespace qs::ui
