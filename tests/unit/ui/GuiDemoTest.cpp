// `quadscan --demo` end to end on the simulated devices: the workstation presses Start, scans the
// calibration sphere, and writes its screenshots and demo.json; the final preview is saved at the
// settled (idle) level of detail, the gaps of the flanks are listed, the curvature legend is set.
// Runs the real GUI executable (QS_GUI_PATH) on the test run's X display.
#include "core/common/Json.h"

#include <gtest/gtest.h>

#include <QImage>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <sys/wait.h>
#include <unistd.h>

#ifndef QS_GUI_PATH
#error "define QS_GUI_PATH (the quadscan executable) for this test target"
#endif

namespace qs {
namespace {

TEST(GuiDemo, ScansTheSphereAndSavesTheSettledPreview) {
    ASSERT_NE(std::getenv("DISPLAY"), nullptr) << "GUI tests run under Xvfb (scripts/test.sh)";
    const std::filesystem::path dir =
        std::filesystem::path(testing::TempDir()) / ("qs_gui_demo_" + std::to_string(::getpid()));
    std::filesystem::remove_all(dir);
    const std::string cmd = std::string(QS_GUI_PATH) + " --demo --object calibration_sphere --timeout 240 --screenshots '" +
                            dir.string() + "' > '" + dir.string() + ".log' 2>&1";
    const int status = std::system(cmd.c_str());
    ASSERT_TRUE(WIFEXITED(status)) << cmd;
    // The program's own log goes into every failure message (a loaded CI machine is where this
    // test fails, and the log is the only trace of why).
    std::string log;
    {
        std::ifstream in(dir.string() + ".log");
        std::ostringstream ss;
        ss << in.rdbuf();
        log = ss.str();
    }
    SCOPED_TRACE("quadscan --demo log:\n" + log);
    ASSERT_EQ(WEXITSTATUS(status), 0) << cmd;

    const Json demo = Json::parseFile((dir / "demo.json").string());
    SCOPED_TRACE("demo.json: " + demo.dump(2));
    EXPECT_EQ(demo.at("state").asString(), "completed");
    const Json& final = demo.at("preview_final");
    EXPECT_TRUE(final.at("detail_complete").asBool()) << "the final preview was saved before the view settled";
    // Idle detail: about one knot per pixel of the mesh in view; the streaming detail draws one
    // per 8 x 8 pixels (a few thousand here).
    EXPECT_GT(final.at("drawn_knots").asInt(), 50000);
    EXPECT_GE(demo.at("gaps").size(), 1u);
    EXPECT_EQ(demo.at("gap_list_rows").asInt(), std::int64_t(demo.at("gaps").size()));
    EXPECT_GT(demo.at("curvature").at("legend_max").asNumber(), demo.at("curvature").at("legend_min").asNumber());
    for (const char* shot : {"preview_midscan.png", "preview_final.png", "gap_list.png", "window_preview.png", "curvature_view.png",
                             "window_curvature.png"}) {
        const QImage image(QString::fromStdString((dir / shot).string()));
        EXPECT_FALSE(image.isNull()) << shot;
        EXPECT_GT(image.width(), 200) << shot;
    }
    if (!testing::Test::HasFailure()) {  // kept for a look when the test failed
        std::filesystem::remove_all(dir);
        std::filesystem::remove(dir.string() + ".log");
    }
}

}  // namespace
}  // namespace qs
