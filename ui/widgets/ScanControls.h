#pragma once
/// \file ScanControls.h
/// Start / pause / resume / stop buttons and the always-enabled emergency stop (Esc and Ctrl+E
/// anywhere in the application), and "Rescan pass" with its pass list (enabled when the session
/// is completed or stopped). Buttons are enabled according to the session state.

#include "core/session/SessionTypes.h"

#include <QWidget>

#include <QStringList>

class QComboBox;
class QPushButton;

namespace qs::ui {

class ScanControls : public QWidget {
    Q_OBJECT
public:
    explicit ScanControls(QWidget* parent = nullptr);

    /// Enables the buttons that make sense in `state` (no session yet: Idle).
    void setState(SessionState state);

    QPushButton* startButton() const { return m_start; }
    QPushButton* pauseButton() const { return m_pause; }
    QPushButton* resumeButton() const { return m_resume; }
    QPushButton* stopButton() const { return m_stop; }
    QPushButton* emergencyButton() const { return m_emergency; }
    QPushButton* rescanButton() const { return m_rescan; }
    QComboBox* rescanPassBox() const { return m_rescanPass; }
    /// The passes offered for a rescan ("0: rot0", ...); index = plan pass index.
    void setPassNames(const QStringList& names);

signals:
    void startRequested();
    void pauseRequested();
    void resumeRequested();
    void stopRequested();
    void emergencyStopRequested();
    void rescanRequested(int pass);

private:
    QPushButton* m_start = nullptr;
    QPushButton* m_pause = nullptr;
    QPushButton* m_resume = nullptr;
    QPushButton* m_stop = nullptr;
    QPushButton* m_emergency = nullptr;
    QComboBox* m_rescanPass = nullptr;
    QPushButton* m_rescan = nullptr;
    SessionState m_state = SessionState::Idle;
};

}  // namespace qs::ui
