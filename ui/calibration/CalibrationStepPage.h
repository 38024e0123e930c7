#pragma once
/// \file CalibrationStepPage.h
/// One wizard page per calibration step: instructions, the step's inputs (image lists; the
/// stage steps move the stage themselves), Run, progress, the quality figures with threshold
/// and PASS/FAIL, and the message. The page is complete (Next enabled) when the step passed.
/// The step runs on a worker (QtConcurrent); progress arrives by queued calls.

#include "ui/calibration/CalibrationService.h"

#include <QFuture>
#include <QWizardPage>

#include <memory>

class QLabel;
class QListWidget;
class QProgressBar;
class QPushButton;
class QSpinBox;
class QCheckBox;
class QTableWidget;

namespace qs::ui {

class CalibrationStepPage : public QWizardPage {
    Q_OBJECT
public:
    CalibrationStepPage(CalibrationStepKind kind, std::shared_ptr<CalibrationService> service, QWidget* parent = nullptr);
    ~CalibrationStepPage() override;

    bool isComplete() const override;
    CalibrationStepKind kind() const noexcept { return m_kind; }
    /// The inputs as currently entered.
    CalibrationInputs inputs() const;
    void setInputs(const CalibrationInputs& inputs);
    const CalibrationStepOutcome& outcome() const noexcept { return m_outcome; }
    bool running() const noexcept { return m_running; }
    QPushButton* runButton() const { return m_run; }
    QTableWidget* figureTable() const { return m_table; }

public slots:
    void runStep();

signals:
    void stepFinished(bool passed);

private:
    class Progress;
    void showOutcome();

    CalibrationStepKind m_kind;
    std::shared_ptr<CalibrationService> m_service;
    std::shared_ptr<Progress> m_progressSink;
    CalibrationStepOutcome m_outcome;
    bool m_running = false;
    QFuture<void> m_future;
    QListWidget* m_images = nullptr;     // camera: board images; laser: on images
    QListWidget* m_offImages = nullptr;  // laser: off images
    QSpinBox* m_roi[4] = {nullptr, nullptr, nullptr, nullptr};
    QCheckBox* m_perRow = nullptr;
    QPushButton* m_run = nullptr;
    QProgressBar* m_bar = nullptr;
    QTableWidget* m_table = nullptr;
    QLabel* m_message = nullptr;
};

}  // namespace qs::ui
