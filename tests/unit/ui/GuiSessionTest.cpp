// Scan plans, rescans, session files, exports and recovery through the real main window on
// simulated devices (SimulatedBackend): the tests use the real widgets and dialogs, drive them
// from the event loop with deadlines, and never wait on a modal dialog (the window opens its
// dialogs with open(), the tests find and press their buttons).
#include "UiTestSupport.h"

#include "app/wiring/SimulatedBackend.h"
#include "core/common/Json.h"
#include "core/io/MeshPly.h"
#include "core/scene/TriangleMesh.h"
#include "core/scene/TriangleMeshIo.h"
#include "ui/dialogs/PlanEditorDialog.h"
#include "ui/models/SessionDirectory.h"
#include "ui/views/CurvatureInspector.h"
#include "ui/views/PreviewView.h"
#include "ui/widgets/GapListWidget.h"
#include "ui/widgets/ProgressPanel.h"
#include "ui/widgets/ScanControls.h"
#include "ui/windows/MainWindow.h"
#include "ui/windows/SessionFileActions.h"

#include <QAction>
#include <QComboBox>
#include <QFile>
#include <QFileInfo>
#include <QMessageBox>
#include <QPushButton>
#include <QSettings>
#include <QTableWidget>
#include <QTemporaryDir>
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <fstream>
#include <memory>

namespace qs {
namespace {

constexpr int kScanDeadlineMs = 240000;
// The planted hole: a 6 x 6 mm square through a 30 x 24 mm plate.
const Eigen::Vector2d kHoleCentre(4.0, 2.0);
constexpr double kHoleHalfMm = 3.0;

std::string writePlate(const QString& dir) {
    TriangleMesh mesh;
    const double step = 0.5;
    const int nx = int(30 / step), ny = int(24 / step);
    for (int j = 0; j <= ny; ++j)
        for (int i = 0; i <= nx; ++i) mesh.vertices.emplace_back(float(-15 + i * step), float(-12 + j * step), 0.0f);
    for (int j = 0; j < ny; ++j)
        for (int i = 0; i < nx; ++i) {
            const Eigen::Vector2d c(-15 + (i + 0.5) * step, -12 + (j + 0.5) * step);
            if ((c - kHoleCentre).cwiseAbs().maxCoeff() < kHoleHalfMm) continue;
            const auto v = [&](int a, int b) { return std::uint32_t(b * (nx + 1) + a); };
            mesh.faces.push_back({v(i, j), v(i + 1, j), v(i + 1, j + 1)});
            mesh.faces.push_back({v(i, j), v(i + 1, j + 1), v(i, j + 1)});
        }
    const std::string path = (dir + "/plate_square_hole.stl").toStdString();
    saveMeshStlBinary(mesh, path);
    return path;
}

class GuiSession : public ::testing::Test {
protected:
    void SetUp() override {
        app::SimulatedBackendParams p;
        p.object = writePlate(objects.path());
        p.sensors = 1;
        p.noiseMm = 0.0;
        backend = std::make_unique<app::SimulatedBackend>(p);
        QSettings().remove(QStringLiteral("sessions"));
    }
    // The app's factory (app/gui/main.cpp): new scans in fresh directories, recovery by journal.
    ui::SessionRequestFactory factory() {
        app::SimulatedBackend* b = backend.get();
        const QString root = sessions.path();
        return [b, root, n = std::make_shared<int>(0)](const ui::SessionRequest& request) {
            SessionParams sp;
            if (!request.resumeDir.empty()) {
                sp.outputDir = request.resumeDir;
                sp.resume = true;
                return std::make_unique<ScanSession>(readSessionPlan(request.resumeDir), b->devices(), sp);
            }
            sp.outputDir = (root + QStringLiteral("/s%1").arg((*n)++)).toStdString();
            return std::make_unique<ScanSession>(request.plan ? *request.plan : b->defaultPlan(), b->devices(), sp);
        };
    }
    void openWindow() {
        window = std::make_unique<ui::MainWindow>(factory(), QStringLiteral("test devices"));
        window->setDefaultPlan(backend->defaultPlan());
        window->resize(1280, 1024);
        window->show();
    }
    // A short plan: `passes` sweeps of the default range at 1 mm (rotations 180 deg apart).
    PlanGeneratorParams shortPlan(int passes) const {
        const PassPlan& d = backend->defaultPlan().passes.front();
        PlanGeneratorParams g;
        g.rotations = passes;
        g.rotationStepDeg = 180.0;
        g.startMm = d.startMm;
        g.endMm = d.endMm;
        g.stepMm = 1.0;
        g.sensors = {0};
        return g;
    }
    bool finished() const {
        const SessionState s = window->controller()->state();
        return s == SessionState::Completed || s == SessionState::Aborted || s == SessionState::Faulted;
    }
    // Runs a plan through the session API (no window), to completion or until `stopAfterLines`.
    std::string scanWithoutWindow(const ScanPlan& plan, std::size_t stopAfterLines = 0) {
        SessionParams sp;
        sp.outputDir = (sessions.path() + QStringLiteral("/api")).toStdString();
        {
            ScanSession s(plan, backend->devices(), sp);
            s.start();
            const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(kScanDeadlineMs);
            if (stopAfterLines) {
                while (s.progress().scanlinesDone < stopAfterLines && std::chrono::steady_clock::now() < deadline &&
                       s.state() != SessionState::Completed)
                    s.waitFinished(std::chrono::steady_clock::now() + std::chrono::milliseconds(20));
                s.emergencyStop();  // the scan is cut off mid-pass
            }
            EXPECT_TRUE(s.waitFinished(deadline));
        }
        return sp.outputDir;
    }
    QTemporaryDir objects, sessions;
    std::unique_ptr<app::SimulatedBackend> backend;
    std::unique_ptr<ui::MainWindow> window;
};

TEST_F(GuiSession, PlanEditorGeneratesValidatesAndStartUsesTheEditedPlan) {
    openWindow();
    ui::PlanEditorDialog* editor = window->openPlanEditor();
    ASSERT_NE(editor, nullptr);
    ASSERT_TRUE(test::waitUntil([&] { return editor->isVisible(); }, 5000));
    EXPECT_EQ(editor->table()->rowCount(), 1);  // the default plan
    ASSERT_TRUE(editor->generate(shortPlan(3)));
    ASSERT_EQ(editor->table()->rowCount(), 3);
    EXPECT_EQ(editor->table()->item(2, ui::PlanEditorDialog::Rotation)->text(), QStringLiteral("360"));

    // A bad value is shown with the pass and field, and OK does not accept it.
    editor->setCell(1, ui::PlanEditorDialog::Step, QStringLiteral("-1"));
    EXPECT_FALSE(editor->plan().has_value());
    EXPECT_TRUE(editor->errorText().contains(QStringLiteral("passes[1].step_mm"))) << editor->errorText().toStdString();
    EXPECT_TRUE(editor->errorText().contains(QStringLiteral("-1")));
    editor->accept();
    EXPECT_TRUE(editor->isVisible());
    editor->setCell(1, ui::PlanEditorDialog::Step, QStringLiteral("abc"));
    EXPECT_FALSE(editor->plan().has_value());
    EXPECT_TRUE(editor->errorText().contains(QStringLiteral("'abc' is not a number"))) << editor->errorText().toStdString();
    editor->setCell(1, ui::PlanEditorDialog::Step, QStringLiteral("1"));
    editor->setCell(0, ui::PlanEditorDialog::Sensors, QStringLiteral("0, x"));
    EXPECT_FALSE(editor->plan().has_value());
    EXPECT_TRUE(editor->errorText().contains(QStringLiteral("'x'"))) << editor->errorText().toStdString();
    editor->setCell(0, ui::PlanEditorDialog::Sensors, QStringLiteral("0"));
    ASSERT_TRUE(editor->plan().has_value()) << editor->errorText().toStdString();

    // Save, then load a file with a bad value: the error names the file, the key and the value.
    const QString good = sessions.path() + "/plan.json", bad = sessions.path() + "/bad_plan.json";
    ASSERT_TRUE(editor->saveFile(good));
    std::string text = Json::parseFile(good.toStdString()).dump(2);
    const std::size_t at = text.find("\"step_mm\"");
    ASSERT_NE(at, std::string::npos);
    const std::size_t colon = text.find(':', at), end = text.find_first_of(",\n}", colon);
    text.replace(colon + 1, end - colon - 1, " -2.5");
    std::ofstream(bad.toStdString()) << text;
    EXPECT_FALSE(editor->loadFile(bad));
    EXPECT_TRUE(editor->errorText().contains(QStringLiteral("bad_plan.json"))) << editor->errorText().toStdString();
    EXPECT_TRUE(editor->errorText().contains(QStringLiteral("step_mm")));
    EXPECT_TRUE(editor->errorText().contains(QStringLiteral("-2.5")));
    EXPECT_EQ(editor->table()->rowCount(), 3);  // the table is unchanged
    ASSERT_TRUE(editor->loadFile(good));
    EXPECT_EQ(editor->table()->rowCount(), 3);
    editor->grab().save(test::artefactDir() + "/plan_editor.png");

    editor->accept();
    ASSERT_TRUE(window->controller()->plan().has_value());
    EXPECT_EQ(window->controller()->plan()->passes.size(), 3u);
    EXPECT_EQ(window->controls()->rescanPassBox()->count(), 3);

    window->controls()->startButton()->click();
    ASSERT_TRUE(test::waitUntil([&] { return finished(); }, kScanDeadlineMs));
    ASSERT_EQ(window->controller()->state(), SessionState::Completed);
    ScanSession* s = window->controller()->session();
    EXPECT_EQ(s->plan().passes.size(), 3u);
    const Json summary = s->summary();
    EXPECT_EQ(summary.at("passes").asInt(), 3);
    EXPECT_EQ(summary.at("passes_completed").asInt(), 3);
    EXPECT_EQ(s->meshes().size(), 3u);  // one sensor
    EXPECT_EQ(summary.at("scanlines").asInt(), 3 * s->plan().passes[0].captureCount());
}

TEST_F(GuiSession, RescanOfAPassAfterCompletionReplacesItsMeshes) {
    openWindow();
    PlanGeneratorParams g = shortPlan(2);
    window->controller()->setPlan(generateScanPlan(g));
    window->controls()->startButton()->click();
    ASSERT_TRUE(test::waitUntil([&] { return finished(); }, kScanDeadlineMs));
    ASSERT_EQ(window->controller()->state(), SessionState::Completed);
    ScanSession* s = window->controller()->session();
    const int lines = s->plan().passes[1].captureCount();
    ASSERT_EQ(s->summary().at("scanlines").asInt(), 2 * lines);
    const std::size_t transitions = window->controller()->transitions().size();

    ui::ScanControls* c = window->controls();
    ASSERT_EQ(c->rescanPassBox()->count(), 2);
    EXPECT_TRUE(c->rescanButton()->isEnabled());
    c->rescanPassBox()->setCurrentIndex(1);
    c->rescanButton()->click();
    EXPECT_EQ(window->controller()->rescanningPass(), 1);
    // The rescan runs (Scanning again) and completes; the progress shows it.
    ASSERT_TRUE(test::waitUntil([&] { return window->controller()->transitions().size() > transitions && finished(); },
                                kScanDeadlineMs));
    ASSERT_EQ(window->controller()->state(), SessionState::Completed);
    bool scannedAgain = false;
    for (std::size_t i = transitions; i < window->controller()->transitions().size(); ++i)
        scannedAgain |= window->controller()->transitions()[i].to == SessionState::Scanning;
    EXPECT_TRUE(scannedAgain);
    EXPECT_EQ(window->controller()->rescanningPass(), -1);

    const std::vector<SessionMesh> meshes = s->meshes();
    ASSERT_EQ(meshes.size(), 2u);
    EXPECT_EQ(meshes[0].pass, 0);
    EXPECT_EQ(meshes[0].meshId, 0);          // attempt 0
    EXPECT_EQ(meshes[1].pass, 1);
    EXPECT_EQ(meshes[1].meshId, 10000 + 100);  // attempt 1 of pass 1
    EXPECT_EQ(meshes[1].grid.rows(), lines);
    EXPECT_TRUE(meshes[1].finished);
    EXPECT_EQ(s->summary().at("scanlines").asInt(), 3 * lines);  // journal: both attempts
    EXPECT_EQ(window->progressPanel()->percent(), 100);
    // The preview shows the new attempt, not the old one.
    ASSERT_TRUE(test::waitUntil([&] { return window->preview()->meshGrid(10100) != nullptr; }, 10000));
    EXPECT_EQ(window->preview()->meshGrid(100), nullptr);
}

TEST_F(GuiSession, OpenedSessionShowsItsMeshGapsAndExports) {
    const ScanPlan plan = backend->defaultPlan();
    const std::string dir = scanWithoutWindow(plan);
    openWindow();
    window->sessionActions()->openSession(QString::fromStdString(dir));
    ASSERT_TRUE(test::waitUntil([&] { return !window->preview()->meshIds().empty() && window->curvature()->model(); },
                                kScanDeadlineMs));
    EXPECT_EQ(window->sessionActions()->currentSessionDir(), QString::fromStdString(dir));
    EXPECT_EQ(window->sessionActions()->recentSessions().value(0), QFileInfo(QString::fromStdString(dir)).absoluteFilePath());

    // The gap list has the planted hole; the preview draws it in the gap colour where it projects.
    const std::vector<int> ids = window->preview()->meshIds();
    ASSERT_EQ(ids.size(), 1u);
    const std::vector<Gap>* gaps = window->preview()->meshGaps(ids[0]);
    ASSERT_NE(gaps, nullptr);
    const Gap* hole = nullptr;
    for (const Gap& g : *gaps)
        if ((g.centroidMm.head<2>() - kHoleCentre).norm() < 1.5) hole = &g;
    ASSERT_NE(hole, nullptr) << gaps->size() << " gaps, none at the hole";
    EXPECT_NEAR(hole->areaMm2, 4 * kHoleHalfMm * kHoleHalfMm, kHoleHalfMm * kHoleHalfMm);
    EXPECT_EQ(std::size_t(window->gapList()->gapCount()), gaps->size());
    bool listed = false;
    for (int row = 0; row < window->gapList()->gapCount(); ++row)
        listed |= window->gapList()->gapAt(row) == std::make_pair(ids[0], int(hole->id));
    EXPECT_TRUE(listed);
    window->showPreviewTab();
    window->preview()->resetCamera();
    const QImage frame = window->preview()->grabFrame();
    frame.save(test::artefactDir() + "/opened_session_preview.png");
    const QPoint px = window->preview()->projectToPixel(hole->centroidMm).toPoint();
    ASSERT_TRUE(frame.rect().contains(px));
    EXPECT_TRUE(test::colorNear(frame.pixelColor(px), ui::kGapColor, 10)) << frame.pixelColor(px).name().toStdString();
    const QPoint platePx = window->preview()->projectToPixel(Eigen::Vector3d(-9, -7, 0)).toPoint();
    EXPECT_FALSE(test::colorNear(frame.pixelColor(platePx), ui::kBackgroundColor, 6));
    EXPECT_FALSE(test::colorNear(frame.pixelColor(platePx), ui::kGapColor, 40));
    window->grab().save(test::artefactDir() + "/main_window_opened_session.png");

    // Exports of the inspected mesh, read back with core/io.
    const auto model = window->curvature()->model();
    const QString ply = sessions.path() + "/export_mesh.ply", curv = sessions.path() + "/export_curvature.ply";
    ASSERT_TRUE(window->sessionActions()->exportMesh(ply));
    const MeshPlyData mesh = readMeshPly(ply.toStdString());
    EXPECT_EQ(mesh.grid.rows(), model->grid().rows());
    EXPECT_EQ(mesh.grid.cols(), model->grid().cols());
    EXPECT_EQ(mesh.grid.validCount(), model->grid().validCount());
    for (const char* ext : {"stl", "obj"}) {
        const QString path = sessions.path() + "/export_mesh." + ext;
        ASSERT_TRUE(window->sessionActions()->exportMesh(path));
        EXPECT_GT(QFileInfo(path).size(), 1000);
    }
    ASSERT_TRUE(window->sessionActions()->exportCurvaturePly(curv));
    const MeshPlyData data = readMeshPly(curv.toStdString());
    const CurvatureField& field = model->field(ui::CurvatureSource::Mesh);
    std::size_t compared = 0;
    for (const char* name : {"K", "H", "k1", "k2"}) {
        const MeshScalar* sc = data.scalar(name);
        ASSERT_NE(sc, nullptr) << name;
        ASSERT_EQ(sc->values.size(), field.size());
        const std::vector<float>& ref = std::string(name) == "K"   ? field.gaussian
                                        : std::string(name) == "H" ? field.mean
                                        : std::string(name) == "k1" ? field.k1
                                                                    : field.k2;
        for (std::size_t i = 0; i < field.size(); ++i) {
            if (!field.valid[i]) {
                EXPECT_TRUE(std::isnan(sc->values[i]));
                continue;
            }
            ASSERT_FLOAT_EQ(sc->values[i], ref[i]) << name << " knot " << i;
            ++compared;
        }
    }
    EXPECT_GT(compared, 4000u);
    // A flat plate: K and H vanish (to the meshing's precision) at the knots away from the rims.
    const MeshScalar* k = data.scalar("K");
    std::size_t flat = 0, valid = 0;
    for (std::size_t i = 0; i < field.size(); ++i)
        if (field.valid[i]) ++valid, flat += std::abs(k->values[i]) < 1e-4;
    EXPECT_GT(double(flat), 0.9 * double(valid));
    // Bad input: a message naming the file and the reason, no crash.
    EXPECT_FALSE(window->sessionActions()->exportMesh(sessions.path() + "/mesh.xyz"));
    EXPECT_TRUE(window->sessionActions()->lastError().contains(QStringLiteral("mesh.xyz")));
    EXPECT_TRUE(window->sessionActions()->lastError().contains(QStringLiteral("unknown extension")));
    EXPECT_FALSE(window->sessionActions()->exportCurvaturePly(QStringLiteral("/nonexistent-dir/c.ply")));
    EXPECT_TRUE(window->sessionActions()->lastError().contains(QStringLiteral("/nonexistent-dir/c.ply")));
    for (QMessageBox* box : window->findChildren<QMessageBox*>()) box->close();

    // Save session as: a complete copy that opens the same.
    const QString copy = sessions.path() + "/copied";
    ASSERT_TRUE(window->sessionActions()->saveSessionAs(copy));
    ASSERT_TRUE(test::waitUntil([&] { return QFileInfo::exists(copy + "/summary.json"); }, 60000));
    ASSERT_TRUE(test::waitUntil([&] { return window->sessionActions()->recentSessions().value(0) == copy; }, 60000));
    const ui::OpenedSession reopened = ui::openSessionDirectory(copy.toStdString());
    EXPECT_TRUE(reopened.completed);
    ASSERT_EQ(reopened.meshes.size(), 1u);
    EXPECT_EQ(reopened.meshes[0].grid.validCount(), model->grid().validCount());
    // Opening a directory without a journal names it.
    window->sessionActions()->openSession(objects.path());
    ASSERT_TRUE(test::waitUntil([&] { return window->sessionActions()->lastError().contains(QStringLiteral("journal.qscan")); },
                                30000));
}

TEST_F(GuiSession, RecoveryPromptReopensAnInterruptedSessionAndStartContinuesIt) {
    ScanPlan plan = generateScanPlan(shortPlan(2));
    const int perPass = plan.passes[0].captureCount();
    const std::string dir = scanWithoutWindow(plan, std::size_t(perPass / 2));
    ASSERT_TRUE(ui::sessionNeedsRecovery(dir));
    const ui::OpenedSession before = ui::openSessionDirectory(dir);
    ASSERT_GT(before.scanlines, 0u);
    ASSERT_LT(before.scanlines, std::size_t(2 * perPass));

    QSettings().setValue(QStringLiteral("sessions/last"), QString::fromStdString(dir));
    openWindow();
    QMessageBox* prompt = window->sessionActions()->offerRecovery();
    ASSERT_NE(prompt, nullptr);
    ASSERT_TRUE(test::waitUntil([&] { return prompt->isVisible(); }, 5000));
    EXPECT_TRUE(prompt->text().contains(QString::fromStdString(dir)));
    prompt->grab().save(test::artefactDir() + "/recovery_prompt.png");
    auto* recover = prompt->findChild<QPushButton*>(QStringLiteral("recoverButton"));
    ASSERT_NE(recover, nullptr);
    recover->click();
    ASSERT_TRUE(window->controller()->recoveredPending());
    ScanSession* s = window->controller()->session();
    ASSERT_NE(s, nullptr);
    EXPECT_EQ(s->recoveredScanlines(), before.scanlines);
    // The recovered scanlines are shown.
    ASSERT_FALSE(window->preview()->meshIds().empty());
    int shownRows = 0;
    for (int id : window->preview()->meshIds()) shownRows += window->preview()->meshGrid(id)->rows();
    EXPECT_EQ(std::size_t(shownRows), before.scanlines);

    window->controls()->startButton()->click();
    ASSERT_TRUE(test::waitUntil([&] { return finished(); }, kScanDeadlineMs));
    ASSERT_EQ(window->controller()->state(), SessionState::Completed);
    EXPECT_EQ(window->controller()->session(), s);  // the same session continued
    const Json summary = s->summary();
    EXPECT_EQ(summary.at("scanlines").asInt(), 2 * perPass);  // nothing missing, nothing twice
    EXPECT_EQ(summary.at("recovered_scanlines").asInt(), std::int64_t(before.scanlines));
    EXPECT_FALSE(ui::sessionNeedsRecovery(dir));
    // Nothing left to recover: no prompt.
    EXPECT_EQ(window->sessionActions()->offerRecovery(), nullptr);
}

// View > Live curvature and the preview's colour combo show the same state whichever is used.
TEST_F(GuiSession, LiveCurvatureActionAndPreviewColourComboStayInSync) {
    openWindow();
    auto* live = window->findChild<QAction*>(QStringLiteral("liveCurvatureAction"));
    ASSERT_NE(live, nullptr);
    ui::PreviewView* preview = window->preview();
    QComboBox* combo = preview->colorModeCombo();
    const auto select = [&](ui::PreviewColorMode m) { combo->setCurrentIndex(combo->findData(int(m))); };
    ASSERT_EQ(preview->colorMode(), ui::PreviewColorMode::Pass);
    EXPECT_FALSE(live->isChecked());

    select(ui::PreviewColorMode::Gaussian);  // K in the combo: the action is on, K stays K
    EXPECT_TRUE(live->isChecked());
    EXPECT_EQ(preview->colorMode(), ui::PreviewColorMode::Gaussian);
    select(ui::PreviewColorMode::Gaps);
    EXPECT_FALSE(live->isChecked());
    EXPECT_EQ(preview->colorMode(), ui::PreviewColorMode::Gaps);

    live->trigger();  // the menu action: H, and the combo shows it
    EXPECT_TRUE(live->isChecked());
    EXPECT_EQ(preview->colorMode(), ui::PreviewColorMode::Mean);
    EXPECT_EQ(combo->currentData().toInt(), int(ui::PreviewColorMode::Mean));
    select(ui::PreviewColorMode::Gaussian);
    EXPECT_TRUE(live->isChecked());
    EXPECT_EQ(preview->colorMode(), ui::PreviewColorMode::Gaussian);
    live->trigger();
    EXPECT_FALSE(live->isChecked());
    EXPECT_EQ(preview->colorMode(), ui::PreviewColorMode::Pass);
    EXPECT_EQ(combo->currentData().toInt(), int(ui::PreviewColorMode::Pass));
}

// quadscan --demo turns remembering off: an interrupted scan is then neither recent nor offered
// for recovery, and QSettings' session keys stay untouched.
TEST_F(GuiSession, ScansNotRememberedLeaveRecentAndLastSessionAlone) {
    openWindow();
    window->sessionActions()->setRememberSessions(false);
    window->controller()->setPlan(generateScanPlan(shortPlan(2)));
    window->controls()->startButton()->click();
    ASSERT_TRUE(test::waitUntil([&] { return window->controller()->session() != nullptr; }, 10000));
    ScanSession* s = window->controller()->session();
    const std::string dir = s->outputDir();
    ASSERT_TRUE(test::waitUntil([&] { return s->progress().scanlinesDone >= 5 || finished(); }, kScanDeadlineMs));
    window->controls()->emergencyButton()->click();
    ASSERT_TRUE(test::waitUntil([&] { return finished(); }, kScanDeadlineMs));
    ASSERT_NE(window->controller()->state(), SessionState::Completed);
    ASSERT_TRUE(ui::sessionNeedsRecovery(dir));  // an interrupted session is on disk...
    EXPECT_FALSE(QSettings().contains(QStringLiteral("sessions/last")));  // ...but not recorded
    EXPECT_FALSE(QSettings().contains(QStringLiteral("sessions/recent")));
    EXPECT_TRUE(window->sessionActions()->recentSessions().isEmpty());
    EXPECT_EQ(window->sessionActions()->offerRecovery(), nullptr);

    // Remembering on again (the default): the same kind of scan is recorded as the last one.
    window->sessionActions()->setRememberSessions(true);
    window->sessionActions()->rememberSession(QString::fromStdString(dir));
    EXPECT_EQ(QSettings().value(QStringLiteral("sessions/last")).toString(), QFileInfo(QString::fromStdString(dir)).absoluteFilePath());
    QMessageBox* prompt = window->sessionActions()->offerRecovery();
    ASSERT_NE(prompt, nullptr);
    prompt->close();
}

}  // namespace
}  // namespace qs
