// quadscan: the workstation GUI. Default: simulated devices (SimulatedBackend) with their
// default plan. `quadscan --demo [--object NAME|FILE] --screenshots DIR` runs a scan unattended.
#include "app/gui/DemoRunner.h"
#include "app/gui/DeviceWiring.h"
#include "app/wiring/SimulatedBackend.h"
#include "ui/windows/MainWindow.h"
#include "ui/windows/SessionFileActions.h"

#include <QApplication>
#include <QCommandLineParser>
#include <QDateTime>
#include <QDir>
#include <QMessageBox>
#include <QStandardPaths>
#include <QSurfaceFormat>
#include <QVTKOpenGLNativeWidget.h>

#include <cstdio>
#include <exception>
#include <memory>

int main(int argc, char** argv) {
    // Before QApplication: VTK needs its OpenGL format on every QOpenGLWidget.
    QSurfaceFormat::setDefaultFormat(QVTKOpenGLNativeWidget::defaultFormat());
    QApplication app(argc, argv);
    QApplication::setOrganizationName(QStringLiteral("QuadScan"));
    QApplication::setApplicationName(QStringLiteral("quadscan"));

    QCommandLineParser cli;
    cli.setApplicationDescription(QStringLiteral("QuadScan workstation: scanning with live gap preview, curvature inspection"));
    cli.addHelpOption();
    const QCommandLineOption demo(QStringLiteral("demo"), QStringLiteral("Run a simulated scan unattended, save screenshots, exit."));
    const QCommandLineOption object(QStringLiteral("object"), QStringLiteral("Sample object name or STL/PLY file (simulated devices)."),
                                    QStringLiteral("NAME|FILE"), QStringLiteral("sphere"));
    const QCommandLineOption shots(QStringLiteral("screenshots"), QStringLiteral("Directory for the demo's screenshots and demo.json."),
                                   QStringLiteral("DIR"), QStringLiteral("out/gui-demo"));
    const QCommandLineOption sensors(QStringLiteral("sensors"), QStringLiteral("Simulated sensors, 1 or 2."), QStringLiteral("N"),
                                     QStringLiteral("2"));
    const QCommandLineOption timeout(QStringLiteral("timeout"), QStringLiteral("Demo time limit, seconds."), QStringLiteral("S"),
                                     QStringLiteral("600"));
    cli.addOptions({demo, object, shots, sensors, timeout});
    cli.process(app);
    const bool isDemo = cli.isSet(demo);

    std::shared_ptr<qs::app::DeviceSet> backend;  // the app's device set (Devices panel + sessions)
    try {
        qs::app::SimulatedBackendParams params;
        params.object = cli.value(object).toStdString();
        params.sensors = cli.value(sensors).toInt();
        backend = qs::app::DeviceSet::simulated(params);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "quadscan: cannot set up the simulated devices: %s\n", e.what());
        if (!isDemo) QMessageBox::critical(nullptr, QStringLiteral("QuadScan"), QString::fromStdString(e.what()));
        return 1;
    }

    const QString sessionRoot = isDemo ? QDir(cli.value(shots)).filePath(QStringLiteral("sessions"))
                                       : QDir(QStandardPaths::writableLocation(QStandardPaths::AppDataLocation))
                                             .filePath(QStringLiteral("sessions"));
    const qs::app::CurrentDevices b(backend);  // follows the Devices panel's choice
    // A new scan gets a fresh directory and the edited plan (or the default); a recovery reopens
    // the interrupted directory with the plan recorded in its journal.
    auto factory = [b, sessionRoot](const qs::ui::SessionRequest& request) {
        qs::SessionParams params;
        if (!request.resumeDir.empty()) {
            params.outputDir = request.resumeDir;
            params.resume = true;
            return std::make_unique<qs::ScanSession>(qs::readSessionPlan(request.resumeDir), b->devices(), params);
        }
        const QString dir = QDir(sessionRoot).filePath(QDateTime::currentDateTimeUtc().toString(QStringLiteral("yyyyMMdd-HHmmss-zzz")));
        QDir().mkpath(dir);
        params.outputDir = dir.toStdString();
        return std::make_unique<qs::ScanSession>(request.plan ? *request.plan : b->defaultPlan(), b->devices(), params);
    };
    const QString description = QStringLiteral("simulated devices: %1").arg(QString::fromStdString(b->objectDescription()));
    int code = 0;
    {
        qs::ui::MainWindow window(qs::ui::SessionRequestFactory(factory), description);
        window.setDefaultPlan(b->defaultPlan());
        window.resize(1260, 960);
        window.show();
        qs::app::wireDevices(window, b);
        if (!isDemo) {
            window.restoreViewSettings();
            window.sessionActions()->offerRecovery();
        }
        std::unique_ptr<qs::app::DemoRunner> runner;
        if (isDemo) {
            runner = std::make_unique<qs::app::DemoRunner>(window, cli.value(shots), QString::fromStdString(b->objectDescription()),
                                                           cli.value(timeout).toDouble());
            runner->start();
        }
        code = QApplication::exec();
    }  // the window (and its session) goes before the devices
    return code;
}
