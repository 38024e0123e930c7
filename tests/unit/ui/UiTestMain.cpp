// GoogleTest main for the GUI tests: VTK's OpenGL surface format, then one QApplication for
// every test (run under Xvfb by scripts/test.sh), with settings private to the process.
#include <QApplication>
#include <QSettings>
#include <QTemporaryDir>
#include <QSurfaceFormat>
#include <QVTKOpenGLNativeWidget.h>
#include <gtest/gtest.h>

#include <cstring>
#include <memory>

int main(int argc, char** argv) {
    // Test discovery (gtest_discover_tests at build time) runs without a display: list only.
    bool listOnly = false;
    for (int i = 1; i < argc; ++i) listOnly |= std::strcmp(argv[i], "--gtest_list_tests") == 0;
    QSurfaceFormat::setDefaultFormat(QVTKOpenGLNativeWidget::defaultFormat());
    std::unique_ptr<QApplication> app;
    if (!listOnly) app = std::make_unique<QApplication>(argc, argv);
    QApplication::setOrganizationName(QStringLiteral("QuadScanTests"));
    // Every test process gets its own settings file: ctest runs GUI tests in parallel, and a
    // shared ~/.config/QuadScanTests would let one test's "last session" leak into another's.
    QTemporaryDir settingsDir;
    QSettings::setDefaultFormat(QSettings::IniFormat);
    QSettings::setPath(QSettings::IniFormat, QSettings::UserScope, settingsDir.path());
    ::testing::InitGoogleTest(&argc, argv);
    return RUN_ALL_TESTS();
}
