#pragma once
/// \file HtmlReport.h
/// The scan report: one self-contained HTML page (inline CSS, inline SVG figures generated here,
/// no script, no external file, image or link) summarising a session directory as
/// `quadscan-cli scan` writes it (summary.json, gaps.json, mesh_pass<P>_sensor<S>.ply): passes,
/// scanlines, points, per-pass coverage and gaps with a coverage/gap map of each grid, curvature
/// statistics with a histogram of the mean curvature H, and, when given, registration residuals
/// (the JSON `quadscan-cli register --json` prints) and probed points (a CSV x,y,z,K,H,k1,k2).

#include "core/analysis/CurvatureField.h"
#include "core/common/Json.h"
#include "core/common/ProgressSink.h"
#include "core/mesh/QuadGrid.h"

#include <Eigen/Core>

#include <string>
#include <vector>

namespace qs {

/// A probed surface point: position (mm) and curvature there (K 1/mm^2, H k1 k2 1/mm).
struct ProbePoint {
    Eigen::Vector3d position = Eigen::Vector3d::Zero();
    double gaussian = 0.0, mean = 0.0, k1 = 0.0, k2 = 0.0;
};

/// One mesh of the session (one pass of one sensor).
struct ReportPass {
    int pass = 0, sensor = 0;
    std::string meshFile;  ///< file name inside the session directory
    QuadGrid grid;
    Json gaps = Json::array();  ///< gapToJson objects (core/report/GapReport.h)
    /// Curvature at the knots: from the mesh PLY's K H k1 k2 scalars when it has them, else the
    /// quadric fit of core/analysis/MeshCurvature.h (radius 2).
    CurvatureField curvature;
    std::string curvatureSource;  ///< "mesh PLY scalars K H k1 k2" or "quadric fit (radius 2)"
};

struct SessionReport {
    std::string directory;
    Json summary;  ///< summary.json (null when the directory has none)
    std::vector<ReportPass> passes;
    /// register --json output: one object, or an array of them (null = not given).
    Json registration;
    std::vector<ProbePoint> probes;
};

struct HtmlReportParams {
    std::string title = "QuadScan scan report";
    /// Coverage maps are drawn with at most this many cells per side (the grid is binned), >= 8.
    int mapMaxCells = 160;
    /// Bins of the curvature histogram (>= 4), spanning the 1st to 99th percentile of H.
    int histogramBins = 40;
    /// Timestamp printed in the page ("" = none), so that tests can compare whole pages.
    std::string generatedAt;
};

/// Knots of a grid: valid, invalid inside a gap (gapId >= 0), and the coverage
/// valid / (valid + gap knots): the share of the scanned region that was measured.
struct CoverageStats {
    std::size_t knots = 0, valid = 0, gapKnots = 0;
    double coverage() const noexcept { return valid + gapKnots == 0 ? 0.0 : double(valid) / double(valid + gapKnots); }
};
CoverageStats coverageStats(const QuadGrid& grid) noexcept;

/// Reads a session directory. Throws FormatError naming the file for a missing directory, a
/// malformed summary.json/gaps.json or mesh PLY, or a directory without any mesh_pass*.ply.
SessionReport loadSessionReport(const std::string& directory, ProgressSink* progress = nullptr);

/// Reads the probe CSV: a header naming at least x, y, z, K, H, k1, k2 (any order, other columns
/// ignored, comma separated), one probe per line. Throws FormatError(path, "line N", ...).
std::vector<ProbePoint> readProbeCsv(const std::string& path);
std::vector<ProbePoint> parseProbeCsv(const std::string& text, const std::string& name);

/// The HTML page. Numbers are printed with 6 significant digits (coverage in %, one decimal).
std::string formatHtmlReport(const SessionReport& report, const HtmlReportParams& params = {});
/// Writes formatHtmlReport to path; FormatError naming the path on I/O errors.
void writeHtmlReport(const SessionReport& report, const std::string& path, const HtmlReportParams& params = {});

}  // namespace qs
