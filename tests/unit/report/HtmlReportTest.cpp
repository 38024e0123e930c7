// The HTML scan report: numbers of a known synthetic session, well-formed self-contained HTML, and
// the whole path through `quadscan-cli scan` + `quadscan-cli report` on a simulated session.

#include "tests/common/CliRunner.h"

#include "core/common/Error.h"
#include "core/common/Json.h"
#include "core/io/FileBytes.h"
#include "core/io/MeshPly.h"
#include "core/report/HtmlReport.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace qs {
namespace {
namespace fs = std::filesystem;

std::string tempDir(const std::string& name) {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    const fs::path d = fs::temp_directory_path() / ("qs_report_" + std::string(info->name()) + "_" + name);
    fs::remove_all(d);
    fs::create_directories(d);
    return d.string();
}

/// Checks that every non-void element is closed in order; returns "" or what is wrong.
std::string tagBalance(const std::string& html) {
    std::vector<std::string> stack;
    std::size_t i = 0;
    while ((i = html.find('<', i)) != std::string::npos) {
        const std::size_t e = html.find('>', i);
        if (e == std::string::npos) return "unterminated tag at " + std::to_string(i);
        std::string tag = html.substr(i + 1, e - i - 1);
        i = e + 1;
        if (tag.empty() || tag[0] == '!') continue;  // doctype
        const bool closing = tag[0] == '/';
        const bool selfClosing = tag.back() == '/';
        std::string name = tag.substr(closing ? 1 : 0);
        name = name.substr(0, name.find_first_of(" /"));
        if (name == "meta" || name == "br" || name == "hr" || name == "img" || name == "input" || selfClosing) continue;
        if (!closing) {
            stack.push_back(name);
        } else {
            if (stack.empty() || stack.back() != name)
                return "</" + name + "> closes <" + (stack.empty() ? std::string("nothing") : stack.back()) + ">";
            stack.pop_back();
        }
    }
    return stack.empty() ? std::string() : "<" + stack.back() + "> never closed";
}

/// No fetch of anything outside the page: no src/href attributes, scripts, stylesheets or CSS urls.
void expectSelfContained(const std::string& html) {
    for (const char* bad : {" src=", " href=", "<script", "<link", "url(", "@import", "<img", "<iframe"})
        EXPECT_EQ(html.find(bad), std::string::npos) << bad;
}

/// Session directory with two meshes: pass 0 a 30 x 40 sphere cap (r = 50 mm) with a 4 x 5 gap,
/// pass 1 a 20 x 20 plane whose PLY carries K H k1 k2 scalars (H = 0.01 everywhere).
std::string syntheticSession() {
    const std::string dir = tempDir("session");
    QuadGrid a(30, 40);
    for (int r = 0; r < 30; ++r)
        for (int c = 0; c < 40; ++c) {
            if (r >= 10 && r < 14 && c >= 20 && c < 25) {
                a.setGapId(r, c, 0);
                continue;
            }
            const double th = 0.02 * (r - 15), ph = 0.02 * (c - 20);
            a.setKnot(r, c, Eigen::Vector3f(float(50 * std::sin(ph) * std::cos(th)), float(50 * std::sin(th)),
                                            float(50 * std::cos(ph) * std::cos(th))));
        }
    writeMeshPly(a, dir + "/mesh_pass0_sensor0.ply");
    QuadGrid b(20, 20);
    for (int r = 0; r < 20; ++r)
        for (int c = 0; c < 20; ++c) b.setKnot(r, c, Eigen::Vector3f(float(c), float(r), 0.0f));
    writeMeshPly(b, dir + "/mesh_pass1_sensor0.ply",
                 {{"K", std::vector<float>(400, 1e-4f)}, {"H", std::vector<float>(400, 0.01f)},
                  {"k1", std::vector<float>(400, 0.01f)}, {"k2", std::vector<float>(400, 0.01f)}});
    const Json gap = Json::Object{{"id", Json(0)},          {"knots", Json(20)},       {"area_mm2", Json(12.5)},
                                  {"closable", Json(true)}, {"closed", Json(false)}};
    const Json gaps = Json::Object{{"meshes", Json(Json::Array{
                                                  Json(Json::Object{{"pass", Json(0)}, {"sensor", Json(0)},
                                                                    {"mesh", Json("mesh_pass0_sensor0.ply")},
                                                                    {"gaps", Json(Json::Array{gap})}}),
                                                  Json(Json::Object{{"pass", Json(1)}, {"sensor", Json(0)},
                                                                    {"mesh", Json("mesh_pass1_sensor0.ply")},
                                                                    {"gaps", Json::array()}})})}};
    writeFileBytes(dir + "/gaps.json", gaps.dump(2));
    const Json summary = Json::Object{{"plan", Json("test <plan> & co")}, {"passes", Json(2)}, {"scanlines", Json(77)},
                                      {"points", Json(12345)}, {"gaps", Json(1)}, {"open_gap_area_mm2", Json(12.5)}};
    writeFileBytes(dir + "/summary.json", summary.dump(2));
    return dir;
}

TEST(HtmlReport, SyntheticSessionGivesTheKnownNumbers) {
    const std::string dir = syntheticSession();
    SessionReport rep = loadSessionReport(dir);
    ASSERT_EQ(rep.passes.size(), 2u);
    const CoverageStats c0 = coverageStats(rep.passes[0].grid);
    EXPECT_EQ(c0.valid, 1180u);
    EXPECT_EQ(c0.gapKnots, 20u);
    EXPECT_NEAR(c0.coverage(), 1180.0 / 1200.0, 1e-12);
    EXPECT_EQ(rep.passes[0].curvatureSource, "quadric fit (radius 2)");
    EXPECT_EQ(rep.passes[1].curvatureSource, "mesh PLY scalars K H k1 k2");
    // The quadric fit on a sphere of radius 50 mm: |H| = 1/50, K = 1/2500 at interior knots.
    std::vector<float> h;
    for (std::size_t i = 0; i < rep.passes[0].curvature.size(); ++i)
        if (rep.passes[0].curvature.valid[i]) h.push_back(std::abs(rep.passes[0].curvature.mean[i]));
    ASSERT_GT(h.size(), 1000u);
    std::nth_element(h.begin(), h.begin() + long(h.size() / 2), h.end());
    EXPECT_NEAR(h[h.size() / 2], 0.02, 2e-4);

    rep.probes = parseProbeCsv("x,y,z,K,H,k1,k2,note\n1.5,2.5,3.5,0.0004,-0.02,-0.02,-0.02,first\n", "p.csv");
    rep.registration = Json::Object{{"source", Json("a.ply")}, {"target", Json("b.ply")}, {"method", Json("grid")},
                                    {"rms", Json(0.0123)},     {"fitness", Json(0.87)},   {"iterations", Json(9)},
                                    {"stop_reason", Json("converged")}};
    HtmlReportParams p;
    p.generatedAt = "2026-12-14";
    const std::string html = formatHtmlReport(rep, p);
    EXPECT_EQ(tagBalance(html), "");
    expectSelfContained(html);
    EXPECT_NE(html.find("<td id=\"summary-points\">12345</td>"), std::string::npos);
    EXPECT_NE(html.find("<td id=\"summary-scanlines\">77</td>"), std::string::npos);
    EXPECT_NE(html.find("test &lt;plan&gt; &amp; co"), std::string::npos) << "text is escaped";
    EXPECT_NE(html.find("<tr id=\"pass-0-0\"><td>0</td><td>0</td><td class=\"l\">mesh_pass0_sensor0.ply</td><td>30</td><td>40</td>"
                        "<td>1180</td><td>20</td><td>98.3 %</td><td>1</td><td>12.5</td></tr>"),
              std::string::npos);
    EXPECT_NE(html.find("<td>400</td><td>0</td><td>100 %</td><td>0</td><td>0</td>"), std::string::npos) << "the plane";
    EXPECT_NE(html.find("<td>H (1/mm)</td><td>400</td><td>0.01</td><td>0.01</td><td>0.01</td><td>0.01</td>"), std::string::npos);
    EXPECT_NE(html.find("<td>0.0123</td><td>0.87</td><td>9</td><td>converged</td>"), std::string::npos);
    EXPECT_NE(html.find("<td>1.5</td><td>2.5</td><td>3.5</td><td>0.0004</td><td>-0.02</td>"), std::string::npos);
    EXPECT_EQ(std::count(html.begin(), html.end(), '\0'), 0);
    const auto svgs = [&] {
        std::size_t n = 0;
        for (std::size_t i = 0; (i = html.find("<svg ", i)) != std::string::npos; ++i) ++n;
        return n;
    }();
    EXPECT_EQ(svgs, 3u) << "two coverage maps and one histogram";
    EXPECT_NE(html.find("fill=\"#d9453b\""), std::string::npos) << "the gap is drawn";
}

TEST(HtmlReport, BadInputGivesClearErrors) {
    EXPECT_THROW((void)loadSessionReport("/nonexistent/session"), FormatError);
    const std::string empty = tempDir("empty");
    try {
        (void)loadSessionReport(empty);
        FAIL();
    } catch (const FormatError& e) {
        EXPECT_NE(std::string(e.what()).find("no mesh in the session directory"), std::string::npos) << e.what();
    }
    writeFileBytes(empty + "/gaps.json", "{\"meshes\": [{\"pass\": 0}]}");
    try {
        (void)loadSessionReport(empty);
        FAIL();
    } catch (const FormatError& e) {
        EXPECT_NE(std::string(e.what()).find("gaps.json"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("sensor"), std::string::npos) << e.what();
    }
    try {
        (void)parseProbeCsv("x,y,z,K,H,k1\n", "p.csv");
        FAIL();
    } catch (const FormatError& e) {
        EXPECT_NE(std::string(e.what()).find("\"k2\" is missing"), std::string::npos) << e.what();
    }
    try {
        (void)parseProbeCsv("x,y,z,K,H,k1,k2\n1,2,3,4,5,6\n1,2,3,4,five,6,7\n", "p.csv");
        FAIL();
    } catch (const FormatError& e) {
        EXPECT_NE(std::string(e.what()).find("line 2"), std::string::npos) << e.what();
    }
    try {
        (void)parseProbeCsv("x,y,z,K,H,k1,k2\n1,2,3,4,five,6,7\n", "p.csv");
        FAIL();
    } catch (const FormatError& e) {
        EXPECT_NE(std::string(e.what()).find("p.csv: line 2: column H: \"five\""), std::string::npos) << e.what();
    }
    SessionReport r;
    HtmlReportParams p;
    p.histogramBins = 1;
    EXPECT_THROW((void)formatHtmlReport(r, p), InvalidArgument);
}

int runCli(const std::string& args, std::string& out) {
    const test::CliRun r = test::runCli(args);
    out = r.out;
    return r.exitCode;
}

TEST(HtmlReport, SimulatedScanSessionThroughTheCli) {
    const std::string dir = tempDir("scan");
    std::string out;
    ASSERT_EQ(runCli("scan --out " + dir + " --sensors 1 --noise 0 --step 1 --json", out), 0) << out;
    const Json summary = Json::parseFile(dir + "/summary.json");
    const std::string html = dir + "/report.html";
    ASSERT_EQ(runCli("report " + dir + " --out " + html + " --json", out), 0) << out;
    const Json j = Json::parse(out);
    std::size_t valid = 0;
    for (const auto& e : fs::directory_iterator(dir))
        if (e.path().extension() == ".ply" && e.path().filename().string().rfind("mesh_pass", 0) == 0)
            valid += readMeshPly(e.path().string()).grid.validCount();
    EXPECT_GT(valid, 0u);
    EXPECT_EQ(std::size_t(j.at("valid_knots").asInt()), valid);
    EXPECT_EQ(std::size_t(j.at("meshes").asInt()), summary.at("meshes").size());
    const std::string text = readFileBytes(html);
    EXPECT_EQ(tagBalance(text), "");
    expectSelfContained(text);
    EXPECT_NE(text.find("<td id=\"summary-points\">" + std::to_string(summary.at("points").asInt()) + "</td>"), std::string::npos);
    // Bad input through the CLI: exit 1 with the path in the message is covered by the core test;
    // a missing --out is a usage error (2).
    EXPECT_EQ(runCli("report " + dir, out), 2);
}

}  // namespace
}  // namespace qs
