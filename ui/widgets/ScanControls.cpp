#include "ui/widgets/ScanControls.h"

#include <QComboBox>
#include <QHBoxLayout>
#include <QPushButton>
#include <QShortcut>

namespace qs::ui {

ScanControls::ScanControls(QWidget* parent) : QWidget(parent) {
    auto* layout = new QHBoxLayout(this);
    layout->setContentsMargins(4, 2, 4, 2);
    auto make = [&](const QString& text, const QString& tip, const QKeySequence& key) {
        auto* b = new QPushButton(text, this);
        b->setToolTip(key.isEmpty() ? tip : tip + QStringLiteral(" (%1)").arg(key.toString(QKeySequence::NativeText)));
        if (!key.isEmpty()) b->setShortcut(key);
        layout->addWidget(b);
        return b;
    };
    m_start = make(tr("&Start"), tr("Start the scan plan on the connected devices"), QKeySequence(Qt::Key_F5));
    m_pause = make(tr("&Pause"), tr("Pause after the current capture"), QKeySequence(Qt::Key_F6));
    m_resume = make(tr("&Resume"), tr("Continue a paused scan"), QKeySequence(Qt::Key_F7));
    m_stop = make(tr("S&top"), tr("End the scan after the current capture (decelerating stop)"),
                  QKeySequence(Qt::Key_F8));
    layout->addSpacing(8);
    m_rescanPass = new QComboBox(this);
    m_rescanPass->setObjectName(QStringLiteral("rescanPass"));
    m_rescanPass->setToolTip(tr("Pass to scan again"));
    m_rescanPass->setMinimumContentsLength(10);
    layout->addWidget(m_rescanPass);
    m_rescan = make(tr("Resc&an pass"), tr("Scan the chosen pass again; its new meshes replace the old ones"),
                    QKeySequence(Qt::CTRL | Qt::Key_R));
    layout->addSpacing(16);
    m_emergency = make(tr("EMERGENCY STOP"), tr("Stop all axes immediately (Esc or Ctrl+E)"), QKeySequence());
    m_emergency->setObjectName(QStringLiteral("emergencyStop"));
    m_emergency->setStyleSheet(QStringLiteral(
        "QPushButton { background: #c0101a; color: white; font-weight: bold; padding: 4px 14px; }"));
    // Application-wide so that the focus widget never swallows it.
    for (const QKeySequence& key : {QKeySequence(Qt::Key_Escape), QKeySequence(Qt::CTRL | Qt::Key_E)}) {
        auto* sc = new QShortcut(key, this);
        sc->setContext(Qt::ApplicationShortcut);
        connect(sc, &QShortcut::activated, this, &ScanControls::emergencyStopRequested);
    }
    connect(m_start, &QPushButton::clicked, this, &ScanControls::startRequested);
    connect(m_pause, &QPushButton::clicked, this, &ScanControls::pauseRequested);
    connect(m_resume, &QPushButton::clicked, this, &ScanControls::resumeRequested);
    connect(m_stop, &QPushButton::clicked, this, &ScanControls::stopRequested);
    connect(m_emergency, &QPushButton::clicked, this, &ScanControls::emergencyStopRequested);
    connect(m_rescan, &QPushButton::clicked, this, [this] {
        if (m_rescanPass->currentIndex() >= 0) emit rescanRequested(m_rescanPass->currentIndex());
    });
    setState(SessionState::Idle);
}

void ScanControls::setState(SessionState state) {
    const bool running = state == SessionState::Connecting || state == SessionState::Homing ||
                         state == SessionState::Scanning || state == SessionState::Paused;
    m_start->setEnabled(!running);
    m_pause->setEnabled(state == SessionState::Scanning);
    m_resume->setEnabled(state == SessionState::Paused);
    m_stop->setEnabled(running);
    m_emergency->setEnabled(true);  // always
    m_state = state;
    // ScanSession::rescanPass needs a finished (or stopped) session.
    m_rescan->setEnabled(m_rescanPass->count() > 0 &&
                         (state == SessionState::Completed || state == SessionState::Aborted));
}

void ScanControls::setPassNames(const QStringList& names) {
    const int current = m_rescanPass->currentIndex();
    m_rescanPass->clear();
    m_rescanPass->addItems(names);
    if (current >= 0 && current < names.size()) m_rescanPass->setCurrentIndex(current);
    setState(m_state);
}

}  // namespace qs::ui
