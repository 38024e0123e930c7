#include "ui/windows/SessionFileActions.h"

#include "ui/models/Exports.h"
#include "ui/models/SessionDirectory.h"
#include "ui/views/CurvatureInspector.h"
#include "ui/views/PreviewView.h"
#include "ui/widgets/TaskProgressDialog.h"
#include "ui/windows/MainWindow.h"

#include <QAction>
#include <QDir>
#include <QFileDialog>
#include <QFileInfo>
#include <QMenu>
#include <QMessageBox>
#include <QPushButton>
#include <QSettings>
#include <QStatusBar>

#include <memory>

namespace qs::ui {

namespace {
const QString kRecentKey = QStringLiteral("sessions/recent");
const QString kLastKey = QStringLiteral("sessions/last");
constexpr int kRecentMax = 8;
}  // namespace

SessionFileActions::SessionFileActions(MainWindow& window, QMenu& fileMenu) : QObject(&window), m_window(window) {
    buildMenu(fileMenu);
}

void SessionFileActions::buildMenu(QMenu& file) {
    QAction* open = file.addAction(tr("&Open session..."), this, [this] {
        QSettings s;
        const QString dir = QFileDialog::getExistingDirectory(&m_window, tr("Open session directory"),
                                                              s.value(QStringLiteral("dirs/session")).toString());
        if (dir.isEmpty()) return;
        s.setValue(QStringLiteral("dirs/session"), QFileInfo(dir).absolutePath());
        openSession(dir);
    });
    open->setShortcut(QKeySequence::Open);
    open->setToolTip(tr("Show a session directory's meshes, gaps and curvature (its journal is re-meshed)"));
    QAction* save = file.addAction(tr("Save session &as..."), this, [this] {
        const QString dir = QFileDialog::getExistingDirectory(&m_window, tr("Copy the session to (a new or empty directory)"));
        if (!dir.isEmpty()) saveSessionAs(dir);
    });
    save->setShortcut(QKeySequence(Qt::CTRL | Qt::SHIFT | Qt::Key_A));
    save->setToolTip(tr("Copy the session directory (journal, plan, meshes, gaps, summary) to another place"));
    m_recentMenu = file.addMenu(tr("&Recent sessions"));
    m_recentMenu->setToolTipsVisible(true);
    refreshRecentMenu();

    QMenu* exp = file.addMenu(tr("&Export"));
    exp->setToolTipsVisible(true);
    auto add = [&](const QString& text, const QString& tip, const QString& key, const QString& filter, const QString& suffix,
                   bool (SessionFileActions::*fn)(const QString&)) {
        QAction* a = exp->addAction(text, this, [=] {
            const QString path = askFile(text, key, filter, suffix);
            if (!path.isEmpty()) (this->*fn)(path);
        });
        a->setToolTip(tip);
        return a;
    };
    add(tr("&Mesh (PLY, STL, OBJ)..."), tr("The inspected mesh: quad PLY with every knot, or triangulated STL/OBJ"),
        QStringLiteral("mesh"), tr("Mesh (*.ply *.stl *.obj)"), QStringLiteral("ply"), &SessionFileActions::exportMesh)
        ->setShortcut(QKeySequence(Qt::CTRL | Qt::SHIFT | Qt::Key_E));
    add(tr("&Curvature PLY..."), tr("The inspected mesh with K, H, k1, k2 per knot (mesh quadric)"), QStringLiteral("curvature"),
        tr("PLY (*.ply)"), QStringLiteral("ply"), &SessionFileActions::exportCurvaturePly);
    add(tr("Fitted &surface (JSON)..."), tr("The least-squares NURBS surface of the inspected mesh"), QStringLiteral("surface"),
        tr("Surface JSON (*.json)"), QStringLiteral("json"), &SessionFileActions::exportSurface);
    exp->addAction(tr("&Probed points (CSV)..."), this, [this] {
        const QString path = askFile(tr("Probed points"), QStringLiteral("probes"), tr("CSV (*.csv)"), QStringLiteral("csv"));
        if (!path.isEmpty() && !m_window.curvature()->exportProbes(path))
            showError(tr("Export probes"), tr("Cannot write %1").arg(path));
    })->setToolTip(tr("The curvature probe list as CSV"));
    exp->addSeparator();
    for (int view = 0; view < 2; ++view) {
        const QString name = view == 0 ? tr("live preview") : tr("curvature view");
        exp->addAction(tr("Screenshot of the %1...").arg(name), this, [this, view, name] {
            const QString path = askFile(tr("Screenshot"), QStringLiteral("screenshot"), tr("PNG (*.png)"), QStringLiteral("png"));
            if (path.isEmpty()) return;
            if (!m_window.saveViewScreenshot(view == 0 ? MainWindow::View::Preview : MainWindow::View::Curvature, path))
                showError(tr("Screenshot"), tr("Cannot write the screenshot %1").arg(path));
        })->setToolTip(tr("Save the %1 as PNG").arg(name));
    }
}

QString SessionFileActions::askFile(const QString& title, const QString& key, const QString& filter, const QString& suffix) {
    QSettings s;
    const QString dirKey = QStringLiteral("dirs/export/") + key;
    QFileDialog dialog(&m_window, title, s.value(dirKey).toString(), filter);
    dialog.setAcceptMode(QFileDialog::AcceptSave);
    dialog.setDefaultSuffix(suffix);
    if (dialog.exec() != QDialog::Accepted || dialog.selectedFiles().isEmpty()) return {};
    const QString path = dialog.selectedFiles().front();
    s.setValue(dirKey, QFileInfo(path).absolutePath());
    return path;
}

void SessionFileActions::showError(const QString& title, const QString& message) {
    m_lastError = message;
    m_window.statusBar()->showMessage(message, 15000);
    auto* box = new QMessageBox(QMessageBox::Warning, title, message, QMessageBox::Ok, &m_window);
    box->setObjectName(QStringLiteral("errorBox"));
    box->setAttribute(Qt::WA_DeleteOnClose);
    box->open();  // not exec(): the event loop (and a scan) keeps running
}

QString SessionFileActions::currentSessionDir() const {
    if (ScanSession* s = m_window.controller()->session()) return QString::fromStdString(s->outputDir());
    return m_openedDir;
}

void SessionFileActions::openSession(const QString& dir) {
    auto result = std::make_shared<OpenedSession>();
    const std::string path = dir.toStdString();
    TaskProgressDialog::run(
        &m_window, tr("Opening session %1...").arg(dir),
        [path, result](ProgressSink& sink) { *result = openSessionDirectory(path, &sink); },
        [this, dir, result](TaskProgressDialog::Outcome outcome, const QString& error) {
            if (outcome == TaskProgressDialog::Outcome::Cancelled) {
                m_window.statusBar()->showMessage(tr("Opening %1 cancelled").arg(dir), 8000);
                return;
            }
            if (outcome == TaskProgressDialog::Outcome::Failed) {
                showError(tr("Open session"), tr("Cannot open the session %1: %2").arg(dir, error));
                return;
            }
            m_openedDir = dir;
            m_window.showMeshes(result->meshes);
            rememberSession(dir);
            std::size_t gaps = 0;
            for (const auto& m : result->meshes) gaps += m.gaps.size();
            m_window.statusBar()->showMessage(tr("Opened %1: %2, %3 scanlines, %4 meshes, %5 gaps")
                                                  .arg(dir, QString::fromStdString(result->state))
                                                  .arg(result->scanlines).arg(result->meshes.size()).arg(gaps),
                                              15000);
            emit sessionOpened(dir);
        });
}

bool SessionFileActions::saveSessionAs(const QString& dir) {
    const QString from = currentSessionDir();
    if (from.isEmpty()) {
        showError(tr("Save session"), tr("There is no session to save yet: scan or open one first"));
        return false;
    }
    const SessionState s = m_window.controller()->state();
    if (m_window.controller()->hasSession() &&
        (s == SessionState::Connecting || s == SessionState::Homing || s == SessionState::Scanning || s == SessionState::Paused)) {
        showError(tr("Save session"), tr("The scan is still running: stop it or let it finish, then save"));
        return false;
    }
    const std::string a = from.toStdString(), b = dir.toStdString();
    TaskProgressDialog::run(
        &m_window, tr("Copying the session to %1...").arg(dir), [a, b](ProgressSink& sink) { copySessionDirectory(a, b, &sink); },
        [this, dir](TaskProgressDialog::Outcome outcome, const QString& error) {
            if (outcome == TaskProgressDialog::Outcome::Failed) {
                showError(tr("Save session"), tr("Cannot save the session to %1: %2").arg(dir, error));
                return;
            }
            if (outcome == TaskProgressDialog::Outcome::Cancelled) {
                m_window.statusBar()->showMessage(tr("Copy to %1 cancelled (partly copied)").arg(dir), 8000);
                return;
            }
            rememberSession(dir);
            m_window.statusBar()->showMessage(tr("Session saved to %1").arg(dir), 8000);
        });
    return true;
}

void SessionFileActions::rememberSession(const QString& dir) {
    if (!m_rememberSessions) return;
    const QString abs = QDir(dir).absolutePath();
    QSettings s;
    QStringList recent = s.value(kRecentKey).toStringList();
    recent.removeAll(abs);
    recent.prepend(abs);
    while (recent.size() > kRecentMax) recent.removeLast();
    s.setValue(kRecentKey, recent);
    s.setValue(kLastKey, abs);
    refreshRecentMenu();
}

QStringList SessionFileActions::recentSessions() const { return QSettings().value(kRecentKey).toStringList(); }

void SessionFileActions::refreshRecentMenu() {
    m_recentMenu->clear();
    const QStringList recent = recentSessions();
    for (int i = 0; i < recent.size(); ++i) {
        const QString dir = recent[i];
        QAction* a = m_recentMenu->addAction(QStringLiteral("&%1 %2").arg(i + 1).arg(dir), this, [this, dir] { openSession(dir); });
        a->setToolTip(tr("Open %1").arg(dir));
    }
    if (recent.isEmpty()) m_recentMenu->addAction(tr("(none)"))->setEnabled(false);
}

QMessageBox* SessionFileActions::offerRecovery() {
    const QString dir = QSettings().value(kLastKey).toString();
    if (dir.isEmpty() || !sessionNeedsRecovery(dir.toStdString())) return nullptr;
    auto* box = new QMessageBox(QMessageBox::Question, tr("Recover the interrupted session?"),
                                tr("The last session did not complete:\n%1\n\nRecover reopens it (every journaled scanline is kept) "
                                   "and Start continues the scan where it stopped.").arg(dir),
                                QMessageBox::NoButton, &m_window);
    box->setObjectName(QStringLiteral("recoveryPrompt"));
    box->setAttribute(Qt::WA_DeleteOnClose);
    QPushButton* recover = box->addButton(tr("&Recover"), QMessageBox::AcceptRole);
    recover->setObjectName(QStringLiteral("recoverButton"));
    recover->setToolTip(tr("Reopen the session and show the recovered scanlines"));
    QPushButton* ignore = box->addButton(tr("&Ignore"), QMessageBox::RejectRole);
    ignore->setToolTip(tr("Leave it on disk; File > Recent sessions can still open it"));
    box->setDefaultButton(recover);
    connect(recover, &QPushButton::clicked, this, [this, dir] {
        if (m_window.controller()->recover(dir)) m_openedDir = dir;
    });
    box->open();
    return box;
}

bool SessionFileActions::exportMesh(const QString& path) {
    const auto model = m_window.curvature()->model();
    if (!model) {
        showError(tr("Export mesh"), tr("No inspected mesh yet (finish or open a scan first)"));
        return false;
    }
    try {
        ui::exportMesh(model->grid(), path.toStdString());
    } catch (const std::exception& e) {
        showError(tr("Export mesh"), tr("Cannot export %1: %2").arg(path, QString::fromStdString(e.what())));
        return false;
    }
    m_window.statusBar()->showMessage(tr("Mesh written to %1").arg(path), 8000);
    return true;
}

bool SessionFileActions::exportCurvaturePly(const QString& path) {
    const auto model = m_window.curvature()->model();
    if (!model) {
        showError(tr("Export curvature"), tr("No curvature yet (finish or open a scan first)"));
        return false;
    }
    try {
        ui::exportCurvaturePly(model->grid(), model->field(CurvatureSource::Mesh), path.toStdString());
    } catch (const std::exception& e) {
        showError(tr("Export curvature"), tr("Cannot export %1: %2").arg(path, QString::fromStdString(e.what())));
        return false;
    }
    m_window.statusBar()->showMessage(tr("Curvature PLY written to %1").arg(path), 8000);
    return true;
}

bool SessionFileActions::exportSurface(const QString& path) {
    const auto model = m_window.curvature()->model();
    if (!model || !model->hasSurface()) {
        showError(tr("Export surface"), model ? tr("No fitted surface: %1").arg(QString::fromStdString(model->surfaceMessage()))
                                              : tr("No inspected mesh yet (finish or open a scan first)"));
        return false;
    }
    try {
        exportSurfaceJson(*model->surfaceFit(), path.toStdString());
    } catch (const std::exception& e) {
        showError(tr("Export surface"), tr("Cannot export %1: %2").arg(path, QString::fromStdString(e.what())));
        return false;
    }
    m_window.statusBar()->showMessage(tr("Surface written to %1").arg(path), 8000);
    return true;
}

}  // namespace qs::ui
