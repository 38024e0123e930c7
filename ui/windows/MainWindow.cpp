#include "ui/windows/MainWindow.h"

#include "ui/devices/DevicePanel.h"
#include "ui/views/CurvatureInspector.h"
#include "ui/views/PreviewView.h"
#include "ui/widgets/GapListWidget.h"
#include "ui/widgets/ProgressPanel.h"
#include "ui/widgets/ScanControls.h"

#include <QAction>
#include <QCloseEvent>
#include <QDockWidget>
#include <QFileDialog>
#include <QLabel>
#include <QMenuBar>
#include <QSettings>
#include <QStatusBar>
#include <QTabWidget>
#include <QToolBar>

namespace qs::ui {

MainWindow::MainWindow(SessionFactory factory, const QString& devicesDescription, QWidget* parent)
    : QMainWindow(parent) {
    setWindowTitle(tr("QuadScan"));
    m_controller = new SessionController(std::move(factory), this);

    m_tabs = new QTabWidget(this);
    m_preview = new PreviewView(m_tabs);
    m_curvature = new CurvatureInspector(m_tabs);
    m_tabs->addTab(m_preview, tr("Live preview"));
    m_tabs->addTab(m_curvature, tr("Curvature"));
    setCentralWidget(m_tabs);

    auto* dock = new QDockWidget(tr("Gaps"), this);
    dock->setObjectName(QStringLiteral("gapDock"));
    m_gapList = new GapListWidget(dock);
    dock->setWidget(m_gapList);
    addDockWidget(Qt::RightDockWidgetArea, dock);
    m_gapDock = dock;

    auto* toolbar = addToolBar(tr("Scan"));
    toolbar->setObjectName(QStringLiteral("scanToolbar"));
    toolbar->setMovable(false);
    m_controls = new ScanControls(toolbar);
    toolbar->addWidget(m_controls);

    m_stateLabel = new QLabel(tr("Idle"), this);
    m_stateLabel->setToolTip(tr("Session state"));
    m_progress = new ProgressPanel(this);
    statusBar()->addWidget(m_stateLabel);
    statusBar()->addWidget(m_progress, 1);
    statusBar()->addPermanentWidget(new QLabel(devicesDescription, this));

    connect(m_controls, &ScanControls::startRequested, m_controller, &SessionController::start);
    connect(m_controls, &ScanControls::pauseRequested, m_controller, &SessionController::pause);
    connect(m_controls, &ScanControls::resumeRequested, m_controller, &SessionController::resume);
    connect(m_controls, &ScanControls::stopRequested, m_controller, &SessionController::stop);
    connect(m_controls, &ScanControls::emergencyStopRequested, m_controller, &SessionController::emergencyStop);
    connect(m_controller, &SessionController::sessionStarted, this, [this] {
        m_preview->clear();
        m_gapList->clear();
        m_listedGaps.clear();
        m_progress->reset();
        m_curvature->clear();
        showPreviewTab();
    });
    connect(m_controller, &SessionController::snapshotReceived, this, &MainWindow::onSnapshot);
    connect(m_controller, &SessionController::progressChanged, m_progress, &ProgressPanel::setProgress);
    connect(m_controller, &SessionController::stateChanged, this, &MainWindow::onStateChanged);
    connect(m_controller, &SessionController::sessionFinished, this, &MainWindow::onFinished);
    connect(m_controller, &SessionController::errorOccurred, this,
            [this](const QString& msg) { statusBar()->showMessage(msg, 15000); });
    connect(m_gapList, &GapListWidget::gapActivated, this, [this](int meshId, int gapId) {
        showPreviewTab();
        m_preview->focusGap(meshId, gapId);
    });

    buildMenus();
    // Devices (owner: guidev): the panel in a dock tabbed behind the gap list (it polls only while
    // shown), and the Devices menu.
    auto* devicesDock = new QDockWidget(tr("Devices"), this);
    devicesDock->setObjectName(QStringLiteral("devicesDock"));
    m_devicePanel = new DevicePanel(m_controller, devicesDock);
    devicesDock->setWidget(m_devicePanel);
    addDockWidget(Qt::RightDockWidgetArea, devicesDock);
    tabifyDockWidget(static_cast<QDockWidget*>(m_gapDock), devicesDock);
    m_gapDock->raise();
    QMenu* devicesMenu = menuBar()->addMenu(tr("&Devices"));
    devicesMenu->addAction(tr("C&hoose devices..."), m_devicePanel, &DevicePanel::chooseDevices);
    devicesMenu->addAction(tr("&Connect"), m_devicePanel, &DevicePanel::connectDevices);
    devicesMenu->addAction(tr("Ca&librate..."), m_devicePanel, &DevicePanel::calibrate);
    devicesMenu->addAction(devicesDock->toggleViewAction());
    QSettings settings;
    restoreGeometry(settings.value(QStringLiteral("mainWindow/geometry")).toByteArray());
    restoreState(settings.value(QStringLiteral("mainWindow/state")).toByteArray());
}

MainWindow::~MainWindow() = default;

QWidget* MainWindow::gapDock() const { return m_gapDock; }
void MainWindow::showPreviewTab() { m_tabs->setCurrentWidget(m_preview); }
void MainWindow::showCurvatureTab() { m_tabs->setCurrentWidget(m_curvature); }

void MainWindow::buildMenus() {
    QMenu* file = menuBar()->addMenu(tr("&File"));
    QAction* shot = file->addAction(tr("Save &screenshot..."), this, [this] {
        const QString path = QFileDialog::getSaveFileName(this, tr("Save screenshot"), QString(), tr("PNG (*.png)"));
        if (!path.isEmpty()) saveScreenshot(path);
    });
    shot->setShortcut(QKeySequence(Qt::CTRL | Qt::SHIFT | Qt::Key_S));
    file->addSeparator();
    file->addAction(tr("&Quit"), this, &QWidget::close)->setShortcut(QKeySequence::Quit);

    QMenu* scan = menuBar()->addMenu(tr("&Scan"));
    scan->addAction(tr("&Start"), m_controller, &SessionController::start);
    scan->addAction(tr("&Pause"), m_controller, &SessionController::pause);
    scan->addAction(tr("&Resume"), m_controller, &SessionController::resume);
    scan->addAction(tr("S&top"), m_controller, &SessionController::stop);
    scan->addAction(tr("&Emergency stop (Esc, Ctrl+E)"), m_controller, &SessionController::emergencyStop);

    QMenu* view = menuBar()->addMenu(tr("&View"));
    view->addAction(tr("&Live preview"), this, &MainWindow::showPreviewTab)->setShortcut(QKeySequence(Qt::CTRL | Qt::Key_1));
    view->addAction(tr("&Curvature"), this, &MainWindow::showCurvatureTab)->setShortcut(QKeySequence(Qt::CTRL | Qt::Key_2));
    view->addAction(tr("&Reset camera"), m_preview, &PreviewView::resetCamera)->setShortcut(QKeySequence(Qt::Key_R));
    QAction* live = view->addAction(tr("Live &curvature in the preview"));
    live->setCheckable(true);
    live->setShortcut(QKeySequence(Qt::Key_C));
    live->setToolTip(tr("Colour the growing meshes by mean curvature H (-0.05 to 0.05 1/mm)"));
    connect(live, &QAction::toggled, m_preview, [this](bool on) { m_preview->setLiveCurvature(on); });
    view->addAction(static_cast<QDockWidget*>(m_gapDock)->toggleViewAction());
}

void MainWindow::onSnapshot(const SessionSnapshotPtr& snapshot) {
    try {
        m_preview->applySnapshot(*snapshot);
    } catch (const std::exception& e) {
        statusBar()->showMessage(tr("Preview: %1").arg(QString::fromStdString(e.what())), 15000);
        return;
    }
    for (const MeshRowsUpdate& u : snapshot->meshes) {
        auto& listed = m_listedGaps[u.meshId];
        if (u.gaps.size() == listed && !u.finished) continue;
        listed = u.gaps.size();
        m_gapList->setMeshGaps(u.meshId, u.pass, u.sensor, u.gaps);
    }
}

void MainWindow::onStateChanged(SessionState state, const QString& reason) {
    m_controls->setState(state);
    m_stateLabel->setText(reason.isEmpty() ? QString::fromLatin1(sessionStateName(state))
                                           : tr("%1 (%2)").arg(QString::fromLatin1(sessionStateName(state)), reason));
}

void MainWindow::onFinished(SessionState state) {
    m_preview->renderNow();
    if (state != SessionState::Completed) return;
    ScanSession* s = m_controller->session();
    if (!s) return;
    m_curvature->setMeshes(s->meshes());
}

bool MainWindow::saveScreenshot(const QString& path) {
    const QImage image = m_tabs->currentWidget() == m_preview ? m_preview->grabFrame() : m_curvature->grabView();
    if (!image.save(path)) {
        statusBar()->showMessage(tr("Cannot write the screenshot %1").arg(path), 15000);
        return false;
    }
    statusBar()->showMessage(tr("Screenshot saved to %1").arg(path), 5000);
    return true;
}

void MainWindow::closeEvent(QCloseEvent* event) {
    QSettings settings;
    settings.setValue(QStringLiteral("mainWindow/geometry"), saveGeometry());
    settings.setValue(QStringLiteral("mainWindow/state"), saveState());
    if (m_controller->hasSession()) m_controller->stop();
    event->accept();
}

}  // namespace qs::ui
