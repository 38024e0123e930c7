#pragma once
/// \file DemoRunner.h
/// `quadscan --demo`: drives the real main window through a simulated scan (presses Start),
/// saves screenshots (mid-scan preview with gaps highlighted, final preview, gap list, curvature
/// view with legend, whole window) and demo.json (gaps, curvature range, probes), then quits.
/// Its sessions are not recorded as recent or last session (QSettings), so they are never
/// offered for recovery.

#include <QObject>
#include <QString>
#include <QTimer>

namespace qs::ui {
class MainWindow;
}

namespace qs::app {

class DemoRunner : public QObject {
    Q_OBJECT
public:
    /// `dir` receives the screenshots and demo.json; `timeoutS` ends a stuck demo with exit code 2.
    DemoRunner(ui::MainWindow& window, QString dir, QString objectDescription, double timeoutS);
    /// Starts the scan from the event loop; the application exits when done (0) or failed (1, 2).
    void start();

private:
    void onSnapshotProgress(double fraction, int gaps);
    void onFinished(int state, const QString& reason);
    void onCurvatureReady();
    void saveFinalPreview();
    bool save(const QImage& image, const QString& name);
    void finish(int code, const QString& error);

    ui::MainWindow& m_window;
    QString m_dir;
    QString m_object;
    QTimer m_deadline;
    QStringList m_shots;
    QString m_state, m_reason;
    bool m_midShot = false;
    bool m_finalShot = false;       // final preview saved (at idle detail, or after a timeout)
    bool m_curvatureWaiting = false;  // the curvature model came before the final preview
    bool m_finalDetailComplete = false;  // the final preview was saved at full idle detail
    std::size_t m_finalDrawnKnots = 0;
    bool m_done = false;
};

}  // namespace qs::app
