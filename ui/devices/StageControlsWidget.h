#pragma once
/// \file StageControlsWidget.h
/// Status and manual control of a motion stage: per axis the feedback position, homed, moving
/// and fault; step jog buttons (- / +) with a step size, hold-to-jog buttons (<< / >>: a jog
/// while pressed, a decelerating stop on release; DevicePanel uses MotionStage::jogVelocity and
/// keeps it alive; only on axes with finite soft limits, which bound every jog), Home, Stop and
/// the laser output.
/// It only emits requests; DevicePanel sends them to the stage's worker.

#include "core/device/StageAxis.h"
#include "core/device/StageStatus.h"

#include <QWidget>

#include <vector>

class QCheckBox;
class QDoubleSpinBox;
class QGridLayout;
class QLabel;
class QPushButton;

namespace qs::ui {

class StageControlsWidget : public QWidget {
    Q_OBJECT
public:
    explicit StageControlsWidget(QWidget* parent = nullptr);

    /// Rebuilds the axis rows (object names position_<axis>, jogPlus_<axis>, jogMinus_<axis>,
    /// holdPlus_<axis>, holdMinus_<axis>). `hasLaser`: the stage has an output "laser".
    void setAxes(const std::vector<StageAxisConfig>& axes, bool hasLaser);
    void setStatus(const StageStatus& status);
    /// false: read-only (a session owns the stage, or no stage): every control is disabled.
    void setInteractive(bool on);
    /// Jog step, axis units (mm for linear axes, deg for rotary axes).
    double stepSize() const;
    void setStepSize(double step);
    void setLaserChecked(bool on);

    QLabel* positionLabel(int axis) const;
    QPushButton* jogButton(int axis, int direction) const;
    QPushButton* homeButton() const { return m_home; }
    QPushButton* laserButton() const { return m_laser; }

signals:
    void jogRequested(int axis, double delta);
    void holdJogStarted(int axis, int direction);
    void holdJogEnded(int axis);
    void homeRequested();
    void stopRequested();
    void laserToggled(bool on);

private:
    struct Row {
        QLabel* position = nullptr;
        QLabel* homed = nullptr;
        QLabel* moving = nullptr;
        QLabel* fault = nullptr;
        QPushButton* minus = nullptr;
        QPushButton* plus = nullptr;
        QPushButton* holdMinus = nullptr;
        QPushButton* holdPlus = nullptr;
    };
    std::vector<StageAxisConfig> m_axes;
    std::vector<Row> m_rows;
    QWidget* m_axisBox = nullptr;
    QGridLayout* m_grid = nullptr;
    QDoubleSpinBox* m_step = nullptr;
    QPushButton* m_home = nullptr;
    QPushButton* m_stop = nullptr;
    QPushButton* m_laser = nullptr;
    bool m_interactive = false;
};

}  // namespace qs::ui
