#pragma once
/// \file CalibrationWizard.h
/// "Devices > Calibrate...": camera intrinsics -> laser plane -> stage rotary axis -> stage
/// linear axes, each a CalibrationStepPage that must pass before Next, then a page that saves
/// the calibration file. The wizard sees only CalibrationService (core types, no OpenCV).

#include "ui/calibration/CalibrationService.h"

#include <QWizard>

#include <memory>
#include <vector>

class QLabel;
class QLineEdit;

namespace qs::ui {

class CalibrationStepPage;

class CalibrationWizard : public QWizard {
    Q_OBJECT
public:
    explicit CalibrationWizard(CalibrationService service, QWidget* parent = nullptr);

    CalibrationStepPage* stepPage(CalibrationStepKind kind) const;
    /// Save page: target path (default from QSettings "calibration/lastFile").
    void setSavePath(const QString& path);
    QString savePath() const;
    /// The path written by the last successful save ("" before).
    QString savedPath() const { return m_saved; }

    /// Saves now (Finish does too); returns false and shows why on failure.
    bool saveCalibration();

protected:
    bool validateCurrentPage() override;

private:
    std::shared_ptr<CalibrationService> m_service;
    std::vector<CalibrationStepPage*> m_steps;
    int m_savePageId = -1;
    QLineEdit* m_path = nullptr;
    QLabel* m_summary = nullptr;
    QLabel* m_saveResult = nullptr;
    QString m_saved;
};

}  // namespace qs::ui
