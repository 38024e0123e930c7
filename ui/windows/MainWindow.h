#pragma once
/// \file MainWindow.h
/// The workstation window: scan controls (toolbar), live preview (tab), curvature inspection
/// (tab), gap list (dock), progress and state (status bar), the plan editor (Scan > Edit plan),
/// session files and exports (File, SessionFileActions). It only wires widgets to the
/// SessionController; the app decides which devices the session factory uses.

#include "ui/models/SessionController.h"

#include <QMainWindow>

#include <map>
#include <optional>
#include <vector>

class QLabel;
class QTabWidget;

namespace qs::ui {

class CurvatureInspector;
class DevicePanel;
class GapListWidget;
class PlanEditorDialog;
class PreviewView;
class SessionFileActions;
class ProgressPanel;
class ScanControls;

class MainWindow : public QMainWindow {
    Q_OBJECT
public:
    /// `devicesDescription` is shown in the status bar ("simulated: sphere, 2 sensors").
    MainWindow(SessionFactory factory, const QString& devicesDescription, QWidget* parent = nullptr);
    /// With a factory that takes the edited plan and recovery requests (the app's).
    MainWindow(SessionRequestFactory factory, const QString& devicesDescription, QWidget* parent = nullptr);
    ~MainWindow() override;

    SessionController* controller() const { return m_controller; }
    PreviewView* preview() const { return m_preview; }
    GapListWidget* gapList() const { return m_gapList; }
    ScanControls* controls() const { return m_controls; }
    ProgressPanel* progressPanel() const { return m_progress; }
    CurvatureInspector* curvature() const { return m_curvature; }
    QWidget* gapDock() const;
    /// The Devices dock's panel (devices, jog, camera, calibration).
    DevicePanel* devicePanel() const { return m_devicePanel; }
    SessionFileActions* sessionActions() const { return m_files; }

    /// The plan the editor starts from while none was edited (the devices' default plan).
    void setDefaultPlan(const ScanPlan& plan);
    /// The plan the next Start uses (the edited one, else the default; nullopt when neither).
    std::optional<ScanPlan> currentPlan() const;
    /// Opens the plan editor (non-blocking); OK makes its plan the one of the next Start.
    PlanEditorDialog* openPlanEditor();
    /// Shows meshes read from disk or recovered: preview, gap list, curvature inspection.
    void showMeshes(const std::vector<SessionMesh>& meshes);
    /// Restores the remembered inspection settings (colour map quantity, source, clamping).
    void restoreViewSettings();

    void showPreviewTab();
    void showCurvatureTab();
    /// Saves a screenshot of the current 3D view; returns false and reports when it fails.
    bool saveScreenshot(const QString& path);
    enum class View { Preview, Curvature };
    bool saveViewScreenshot(View view, const QString& path);

protected:
    void closeEvent(QCloseEvent* event) override;

private:
    void buildMenus();
    void updatePassNames();
    void onSnapshot(const SessionSnapshotPtr& snapshot);
    void onStateChanged(SessionState state, const QString& reason);
    void onFinished(SessionState state);

    SessionController* m_controller = nullptr;
    QTabWidget* m_tabs = nullptr;
    PreviewView* m_preview = nullptr;
    CurvatureInspector* m_curvature = nullptr;
    GapListWidget* m_gapList = nullptr;
    QWidget* m_gapDock = nullptr;
    DevicePanel* m_devicePanel = nullptr;
    ScanControls* m_controls = nullptr;
    ProgressPanel* m_progress = nullptr;
    QLabel* m_stateLabel = nullptr;
    SessionFileActions* m_files = nullptr;
    std::optional<ScanPlan> m_defaultPlan;
    std::map<int, std::size_t> m_listedGaps;  // meshId -> gaps listed (refresh when it changes)
};

}  // namespace qs::ui
