#pragma once
/// \file PlanGeneratorDialog.h
/// The few parameters of generateScanPlan (core/session/ScanPlan.h): number of passes, first
/// rotation and rotation step (deg), sweep axis and range (mm), spacing (mm), mode, sensors.

#include "core/session/ScanPlan.h"

#include <QDialog>

class QComboBox;
class QDoubleSpinBox;
class QLineEdit;
class QSpinBox;

namespace qs::ui {

class PlanGeneratorDialog : public QDialog {
    Q_OBJECT
public:
    explicit PlanGeneratorDialog(const PlanGeneratorParams& initial, QWidget* parent = nullptr);
    /// The parameters entered (sensors parsed from "0, 1"; bad entries are dropped, an empty
    /// list is rejected by generateScanPlan with its message).
    PlanGeneratorParams params() const;

private:
    QSpinBox* m_count = nullptr;
    QDoubleSpinBox* m_firstRotation = nullptr;
    QDoubleSpinBox* m_rotationStep = nullptr;
    QLineEdit* m_axis = nullptr;
    QDoubleSpinBox* m_start = nullptr;
    QDoubleSpinBox* m_end = nullptr;
    QDoubleSpinBox* m_spacing = nullptr;
    QComboBox* m_mode = nullptr;
    QDoubleSpinBox* m_velocity = nullptr;
    QLineEdit* m_sensors = nullptr;
    PlanGeneratorParams m_initial;
};

/// "0, 1" -> {0, 1}; throws InvalidArgument naming the entry that is not a non-negative integer.
std::vector<int> parseSensorList(const QString& text);
/// {0, 1} -> "0, 1".
QString formatSensorList(const std::vector<int>& sensors);

}  // namespace qs::ui
