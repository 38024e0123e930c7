#pragma once
/// \file SessionFileActions.h
/// The File menu's session and export actions of the main window: Open session..., Save session
/// as..., Recent sessions (QSettings "sessions/recent"), Export (mesh PLY/STL/OBJ, curvature PLY,
/// surface JSON, probes CSV, screenshots), and the recovery prompt for an interrupted last session
/// ("sessions/last"). Long work (re-meshing a journal, copying) runs in a TaskProgressDialog.
/// Errors go to a message box naming the file and the reason.

#include <QObject>
#include <QString>
#include <QStringList>

class QMenu;
class QMessageBox;

namespace qs::ui {

class MainWindow;

class SessionFileActions : public QObject {
    Q_OBJECT
public:
    SessionFileActions(MainWindow& window, QMenu& fileMenu);

    /// Re-meshes the session directory on a worker and shows it (preview, gap list, curvature).
    /// Returns at once; sessionOpened / the status bar tell the outcome.
    void openSession(const QString& dir);
    /// Copies the current session directory to `dir` on a worker; false when there is none.
    bool saveSessionAs(const QString& dir);
    /// Remembers `dir` as the last and most recent session (unless remembering is off).
    void rememberSession(const QString& dir);
    /// Off: sessions started, opened or saved are not written to "sessions/recent" and
    /// "sessions/last" (QSettings stays untouched). `quadscan --demo` turns it off so that its
    /// scans never show up in the recent list or in the recovery prompt of the next real start.
    void setRememberSessions(bool on) { m_rememberSessions = on; }
    bool remembersSessions() const { return m_rememberSessions; }
    QStringList recentSessions() const;

    /// If the last session directory holds an interrupted journal, shows the (non-blocking)
    /// "recoveryPrompt" message box; its Recover button calls SessionController::recover.
    /// Returns the prompt, or nullptr when there is nothing to recover.
    QMessageBox* offerRecovery();

    /// Export of the inspected mesh / its curvature / the fitted surface; false (message box) on error.
    bool exportMesh(const QString& path);
    bool exportCurvaturePly(const QString& path);
    bool exportSurface(const QString& path);
    /// The directory shown, or of the current session ("" when none).
    QString currentSessionDir() const;
    /// Error message boxes are shown non-blocking (open()); tests read the last text here.
    QString lastError() const { return m_lastError; }

signals:
    void sessionOpened(const QString& dir);

private:
    void buildMenu(QMenu& fileMenu);
    void refreshRecentMenu();
    void showError(const QString& title, const QString& message);
    QString askFile(const QString& title, const QString& key, const QString& filter, const QString& suffix);

    MainWindow& m_window;
    QMenu* m_recentMenu = nullptr;
    QString m_openedDir;
    QString m_lastError;
    bool m_rememberSessions = true;
};

}  // namespace qs::ui
