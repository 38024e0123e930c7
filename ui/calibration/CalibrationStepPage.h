#pragma once
/// \file CalibrationStepPage.h
/// One wizard page per calibration step: instructions, the step's inputs (image lists; the
/// stage steps move the stage themselves), a capture button when the service can take the
/// images from the connected camera (CalibrationService::capture: the simulator renders them,
/// a real camera gives a live frame), Run, progress, the quality figures with threshold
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
    /// A capture is in progress (Run and capture are disabled meanwhile).
    bool capturing() const noexcept { return m_capturing; }
    QPushButton* runButton() const { return m_run; }
    /// nullptr when the service offers no capture for this step.
    QPushButton* captureButton() const { return m_capture; }
    /// The outcome of the last capture.
    const CalibrationCaptureOutcome& captureOutcome() const noexcept { return m_captureOutcome; }
    /// Number of images in the page's first list (camera: boards; laser: laser-on).
    int imageCount() const;
    QTableWidget* figureTable() const { return m_table; }

public slots:
    void runStep();
    /// Captures the step's images on a worker and puts them into the lists.
    void captureImages();

signals:
    void stepFinished(bool passed);
    void captureFinished(bool ok);

private:
    class Progress;
    void showOutcome();

    CalibrationStepKind m_kind;
    std::shared_ptr<CalibrationService> m_service;
    std::shared_ptr<Progress> m_progressSink;
    CalibrationStepOutcome m_outcome;
    bool m_running = false;
    bool m_capturing = false;
    CalibrationCaptureOutcome m_captureOutcome;
    QFuture<void> m_future;
    QFuture<void> m_captureFuture;
    QListWidget* m_images = nullptr;     // camera: board images; laser: on images
    QListWidget* m_offImages = nullptr;  // laser: off images
    QSpinBox* m_roi[4] = {nullptr, nullptr, nullptr, nullptr};
    QCheckBox* m_perRow = nullptr;
    QPushButton* m_run = nullptr;
    QPushButton* m_capture = nullptr;
    QProgressBar* m_bar = nullptr;
    QTableWidget* m_table = nullptr;
    QLabel* m_message = nullptr;
};

}  // namespace qs::ui
