#include "ui/calibration/CalibrationWizard.h"

#include "ui/calibration/CalibrationStepPage.h"

#include <QDir>
#include <QFileDialog>
#include <QHBoxLayout>
#include <QLabel>
#include <QLineEdit>
#include <QPushButton>
#include <QSettings>
#include <QVBoxLayout>

#include <exception>

namespace qs::ui {

namespace {
const char* kLastFileKey = "calibration/lastFile";
}  // namespace

CalibrationWizard::CalibrationWizard(CalibrationService service, QWidget* parent)
    : QWizard(parent), m_service(std::make_shared<CalibrationService>(std::move(service))) {
    setWindowTitle(tr("Calibrate sensor"));
    setWizardStyle(QWizard::ClassicStyle);
    setOption(QWizard::NoBackButtonOnStartPage);
    for (CalibrationStepKind k : {CalibrationStepKind::CameraIntrinsics, CalibrationStepKind::LaserPlane,
                                  CalibrationStepKind::StageRotaryAxis, CalibrationStepKind::StageLinearAxes}) {
        auto* page = new CalibrationStepPage(k, m_service, this);
        m_steps.push_back(page);
        addPage(page);
    }
    auto* save = new QWizardPage(this);
    save->setTitle(tr("Save the calibration"));
    auto* layout = new QVBoxLayout(save);
    m_summary = new QLabel(save);
    m_summary->setWordWrap(true);
    layout->addWidget(m_summary);
    auto* row = new QHBoxLayout();
    m_path = new QLineEdit(save);
    m_path->setObjectName(QStringLiteral("calibrationPath"));
    m_path->setText(QSettings().value(QLatin1String(kLastFileKey), QDir::home().filePath(QStringLiteral("sensor0.json"))).toString());
    auto* browse = new QPushButton(tr("Browse..."), save);
    row->addWidget(m_path, 1);
    row->addWidget(browse);
    layout->addLayout(row);
    m_saveResult = new QLabel(save);
    m_saveResult->setWordWrap(true);
    layout->addWidget(m_saveResult);
    layout->addStretch(1);
    connect(browse, &QPushButton::clicked, this, [this] {
        const QString p = QFileDialog::getSaveFileName(this, tr("Calibration file"), m_path->text(), tr("JSON (*.json)"));
        if (!p.isEmpty()) m_path->setText(p);
    });
    m_savePageId = addPage(save);
    connect(this, &QWizard::currentIdChanged, this, [this](int id) {
        if (id != m_savePageId) return;
        QString text = tr("All steps passed:");
        for (CalibrationStepPage* p : m_steps)
            for (const auto& f : p->outcome().figures)
                if (!f.rule.empty())
                    text += QStringLiteral("<br>%1: %2 %3 (%4)").arg(QString::fromStdString(f.name)).arg(f.value, 0, 'g', 4)
                                .arg(QString::fromStdString(f.unit), QString::fromStdString(f.rule));
        m_summary->setText(text);
    });
    resize(780, 760);  // the figure table shows the truth comparison rows too; fits 1280 x 1024
}

CalibrationStepPage* CalibrationWizard::stepPage(CalibrationStepKind kind) const { return m_steps[std::size_t(int(kind))]; }

void CalibrationWizard::setSavePath(const QString& path) { m_path->setText(path); }
QString CalibrationWizard::savePath() const { return m_path->text(); }

bool CalibrationWizard::saveCalibration() {
    const QString path = m_path->text().trimmed();
    if (path.isEmpty()) {
        m_saveResult->setText(tr("Enter a file name."));
        return false;
    }
    if (!m_service->save) {
        m_saveResult->setText(tr("Saving is not available."));
        return false;
    }
    try {
        m_service->save(path.toStdString());
    } catch (const std::exception& e) {
        m_saveResult->setText(tr("Cannot save: %1").arg(QString::fromStdString(e.what())));
        m_saveResult->setStyleSheet(QStringLiteral("color: #c00000;"));
        return false;
    }
    m_saved = path;
    QSettings().setValue(QLatin1String(kLastFileKey), path);
    m_saveResult->setText(tr("Saved %1").arg(path));
    m_saveResult->setStyleSheet(QStringLiteral("color: #006000;"));
    return true;
}

bool CalibrationWizard::validateCurrentPage() {
    if (currentId() == m_savePageId) return saveCalibration();
    return QWizard::validateCurrentPage();
}

}  // namespace qs::ui
