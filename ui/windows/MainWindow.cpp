#include "ui/windows/MainWindow.h"

#include "ui/dialogs/PlanEditorDialog.h"
#include "ui/models/SessionDirectory.h"
#include "ui/devices/DevicePanel.h"
#include "ui/views/CurvatureInspector.h"
#include "ui/views/PreviewView.h"
#include "ui/widgets/GapListWidget.h"
#include "ui/widgets/ProgressPanel.h"
#include "ui/widgets/ScanControls.h"
#include "ui/windows/SessionFileActions.h"

#include <QAction>
#include <QCloseEvent>
#include <QDockWidget>
#include <QFileDialog>
#include <QLabel>
#include <QMenuBar>
#include <QPushButton>
#include <QShortcut>
#include <QSignalBlocker>
#include <QSettings>
#include <QStatusBar>
#include <QTabWidget>
#include <QToolBar>

namespace qs::ui {

MainWindow::MainWindow(SessionFactory factory, const QString& devicesDescription, QWidget* parent)
    : MainWindow(SessionRequestFactory([f = std::move(factory)](const SessionRequest&) { return f(); }), devicesDescription,
                 parent) {}

MainWindow::MainWindow(SessionRequestFactory factory, const QString& devicesDescription, QWidget* parent)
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
    connect(m_controls, &ScanControls::rescanRequested, m_controller, &SessionController::rescanPass);
    connect(m_controller, &SessionController::sessionStarted, this, [this] {
        m_preview->clear();
        m_gapList->clear();
        m_listedGaps.clear();
        m_progress->reset();
        m_curvature->clear();
        showPreviewTab();
        updatePassNames();
        if (ScanSession* s = m_controller->session()) m_files->rememberSession(QString::fromStdString(s->outputDir()));
    });
    connect(m_controller, &SessionController::recovered, this, [this](std::size_t lines) {
        if (ScanSession* s = m_controller->session()) showMeshes(s->meshes());
        showPreviewTab();
        statusBar()->showMessage(tr("Recovered %1 scanlines; press Start (F5) to continue the scan").arg(lines), 30000);
    });
    connect(m_controller, &SessionController::rescanStarted, this, [this](int pass) {
        // The pass's old meshes go; the others stay (the new attempt streams in as new meshes).
        std::vector<SessionMesh> keep;
        if (ScanSession* s = m_controller->session())
            for (SessionMesh& m : s->meshes())
                if (m.pass != pass) keep.push_back(std::move(m));
        showMeshes(keep);
        m_progress->reset();
        statusBar()->showMessage(tr("Rescanning pass %1").arg(pass), 8000);
    });
    connect(m_controller, &SessionController::snapshotReceived, this, &MainWindow::onSnapshot);
    connect(m_controller, &SessionController::progressChanged, m_progress, &ProgressPanel::setProgress);
    connect(m_controller, &SessionController::stateChanged, this, &MainWindow::onStateChanged);
    connect(m_controller, &SessionController::sessionFinished, this, &MainWindow::onFinished);
    connect(m_controller, &SessionController::errorOccurred, this,
            [this](const QString& msg) { statusBar()->showMessage(msg, 15000); });
    // Start pressed while Connect is still opening the devices: say that the scan waits.
    connect(m_controller, &SessionController::devicesPending, this,
            [this](const QString& msg) { statusBar()->showMessage(msg, 15000); });
    connect(m_gapList, &GapListWidget::gapActivated, this, [this](int meshId, int gapId) {
        showPreviewTab();
        m_preview->focusGap(meshId, gapId);
    });

    m_preview->setToolTip(tr("Live preview: one colour per pass and sensor, gaps in magenta with a yellow outline. "
                             "Drag to rotate, wheel to zoom, R resets the camera"));
    m_gapList->setToolTip(tr("Gaps of the scan (size, area); click one to focus the camera on it"));
    m_progress->setToolTip(tr("Scanlines done of planned, rate and remaining time"));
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
    file->setToolTipsVisible(true);
    m_files = new SessionFileActions(*this, *file);
    file->addSeparator();
    QAction* shot = file->addAction(tr("Save &screenshot..."), this, [this] {
        const QString path = QFileDialog::getSaveFileName(this, tr("Save screenshot"), QString(), tr("PNG (*.png)"));
        if (!path.isEmpty()) saveScreenshot(path);
    });
    shot->setShortcut(QKeySequence(Qt::CTRL | Qt::SHIFT | Qt::Key_S));
    file->addSeparator();
    file->addAction(tr("&Quit"), this, &QWidget::close)->setShortcut(QKeySequence::Quit);

    // The buttons own F5..F8 and Ctrl+R (one owner per key, or Qt calls them ambiguous); the menu
    // shows the keys after a tab and clicks the buttons, so enabling follows the session state.
    QMenu* scan = menuBar()->addMenu(tr("&Scan"));
    scan->setToolTipsVisible(true);
    scan->addAction(tr("Edit &plan...\tCtrl+P"), this, &MainWindow::openPlanEditor)
        ->setToolTip(tr("Edit, generate, load or save the scan plan used by the next Start"));
    auto* planKey = new QShortcut(QKeySequence(Qt::CTRL | Qt::Key_P), this);
    connect(planKey, &QShortcut::activated, this, &MainWindow::openPlanEditor);
    scan->addSeparator();
    auto clickAction = [&](const QString& text, QPushButton* button) {
        scan->addAction(text, button, &QPushButton::click)->setToolTip(button->toolTip());
    };
    clickAction(tr("&Start\tF5"), m_controls->startButton());
    clickAction(tr("&Pause\tF6, Space"), m_controls->pauseButton());
    clickAction(tr("&Resume\tF7"), m_controls->resumeButton());
    clickAction(tr("S&top\tF8"), m_controls->stopButton());
    clickAction(tr("Resc&an the chosen pass\tCtrl+R"), m_controls->rescanButton());
    scan->addSeparator();
    scan->addAction(tr("&Emergency stop\tEsc, Ctrl+E"), m_controller, &SessionController::emergencyStop)
        ->setToolTip(tr("Stop all axes immediately"));
    // Space pauses unless a text field has the focus (they claim Space through ShortcutOverride).
    auto* space = new QShortcut(QKeySequence(Qt::Key_Space), this);
    connect(space, &QShortcut::activated, m_controls->pauseButton(), [this] {
        if (m_controls->pauseButton()->isEnabled()) m_controls->pauseButton()->click();
    });

    QMenu* view = menuBar()->addMenu(tr("&View"));
    view->addAction(tr("&Live preview"), this, &MainWindow::showPreviewTab)->setShortcut(QKeySequence(Qt::CTRL | Qt::Key_1));
    view->addAction(tr("&Curvature"), this, &MainWindow::showCurvatureTab)->setShortcut(QKeySequence(Qt::CTRL | Qt::Key_2));
    view->addAction(tr("&Reset camera"), m_preview, &PreviewView::resetCamera)->setShortcut(QKeySequence(Qt::Key_R));
    QAction* live = view->addAction(tr("Live &curvature in the preview"));
    live->setCheckable(true);
    live->setShortcut(QKeySequence(Qt::Key_C));
    live->setToolTip(tr("Colour the growing meshes by mean curvature H (-0.05 to 0.05 1/mm)"));
    live->setObjectName(QStringLiteral("liveCurvatureAction"));
    live->setChecked(m_preview->liveCurvature());
    connect(live, &QAction::toggled, m_preview, [this](bool on) { m_preview->setLiveCurvature(on); });
    // The preview's colour combo can choose K, H, pass or gaps too: the action shows whether a
    // curvature mode is on. Blocked, so that K chosen in the combo is not turned into H.
    connect(m_preview, &PreviewView::colorModeChanged, live, [this, live] {
        const QSignalBlocker block(live);
        live->setChecked(m_preview->liveCurvature());
    });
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
    statusBar()->showMessage(tr("Session: %1").arg(QString::fromLatin1(sessionStateName(state))), 5000);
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

void MainWindow::setDefaultPlan(const ScanPlan& plan) {
    m_defaultPlan = plan;
    updatePassNames();
}

std::optional<ScanPlan> MainWindow::currentPlan() const {
    return m_controller->plan() ? m_controller->plan() : m_defaultPlan;
}

PlanEditorDialog* MainWindow::openPlanEditor() {
    if (auto* open = findChild<PlanEditorDialog*>(); open && open->isVisible()) {
        open->raise();
        return open;
    }
    const std::optional<ScanPlan> plan = currentPlan();
    auto* dialog = new PlanEditorDialog(plan ? *plan : ScanPlan{}, this);
    dialog->setAttribute(Qt::WA_DeleteOnClose);
    connect(dialog, &QDialog::accepted, this, [this, dialog] {
        if (const auto p = dialog->plan()) {
            m_controller->setPlan(*p);
            updatePassNames();
            statusBar()->showMessage(tr("Plan '%1' (%2 passes) is used by the next Start")
                                         .arg(QString::fromStdString(p->name)).arg(p->passes.size()), 10000);
        }
    });
    dialog->open();
    return dialog;
}

void MainWindow::updatePassNames() {
    std::optional<ScanPlan> plan = currentPlan();
    if (ScanSession* s = m_controller->session()) plan = s->plan();
    QStringList names;
    if (plan)
        for (std::size_t i = 0; i < plan->passes.size(); ++i)
            names << tr("%1: %2").arg(i).arg(QString::fromStdString(plan->passes[i].name));
    m_controls->setPassNames(names);
}

void MainWindow::showMeshes(const std::vector<SessionMesh>& meshes) {
    m_preview->clear();
    m_gapList->clear();
    m_listedGaps.clear();
    try {
        m_preview->applySnapshot(*snapshotOfMeshes(meshes));
    } catch (const std::exception& e) {
        statusBar()->showMessage(tr("Preview: %1").arg(QString::fromStdString(e.what())), 15000);
    }
    for (const SessionMesh& m : meshes) {
        m_gapList->setMeshGaps(m.meshId, m.pass, m.sensor, m.gaps);
        m_listedGaps[m.meshId] = m.gaps.size();
    }
    m_preview->resetCamera();
    m_preview->renderNow();
    if (!meshes.empty()) m_curvature->setMeshes(meshes);
    else m_curvature->clear();
}

void MainWindow::restoreViewSettings() {
    QSettings s;
    if (s.contains(QStringLiteral("inspection/quantity")))
        m_curvature->setQuantity(CurvatureQuantity(s.value(QStringLiteral("inspection/quantity")).toInt()));
    if (s.contains(QStringLiteral("inspection/source")))
        m_curvature->setSource(CurvatureSource(s.value(QStringLiteral("inspection/source")).toInt()));
    m_curvature->setClamp(s.value(QStringLiteral("inspection/clamp"), true).toBool());
    m_curvature->setSymmetric(s.value(QStringLiteral("inspection/symmetric"), false).toBool());
    m_curvature->setDirectionsVisible(s.value(QStringLiteral("inspection/directions"), false).toBool());
}

bool MainWindow::saveViewScreenshot(View view, const QString& path) {
    const QImage image = view == View::Preview ? m_preview->grabFrame() : m_curvature->grabView();
    return !image.isNull() && image.save(path);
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
    settings.setValue(QStringLiteral("inspection/quantity"), int(m_curvature->quantity()));
    settings.setValue(QStringLiteral("inspection/source"), int(m_curvature->source()));
    settings.setValue(QStringLiteral("inspection/clamp"), m_curvature->clampEnabled());
    settings.setValue(QStringLiteral("inspection/symmetric"), m_curvature->symmetricEnabled());
    settings.setValue(QStringLiteral("inspection/directions"), m_curvature->directionsVisible());
    if (m_controller->hasSession()) m_controller->stop();
    event->accept();
}

}  // namespace qs::ui
