// quadscan-cli curvature: per-knot curvature of a scan or mesh (from a NURBS surface or the
// mesh quadric fit) into a mesh PLY with extra vertex properties, statistics and segmentation.

#include "app/cli/Args.h"
#include "app/cli/Commands.h"
#include "app/cli/GridInput.h"
#include "app/cli/ProgressBar.h"

#include "core/analysis/CurvatureField.h"
#include "core/analysis/CurvatureSegmentation.h"
#include "core/analysis/MeshCurvature.h"
#include "core/common/Error.h"
#include "core/common/Json.h"
#include "core/io/InputLoader.h"
#include "core/io/MeshPly.h"
#include "core/io/ScalarFieldPly.h"
#include "core/mesh/MeshPass.h"
#include "core/nurbs/LeastSquaresFit.h"
#include "core/nurbs/SurfaceJson.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>

namespace qs::cli {
namespace {

using Clock = std::chrono::steady_clock;

Json stats(const std::vector<float>& values, const std::vector<std::uint8_t>& valid) {
    std::vector<double> v;
    for (std::size_t i = 0; i < values.size(); ++i)
        if (valid[i] && std::isfinite(values[i])) v.push_back(values[i]);
    Json j = Json::object();
    if (v.empty()) {
        j.set("min", nullptr), j.set("max", nullptr), j.set("mean", nullptr), j.set("median", nullptr);
        return j;
    }
    double sum = 0.0;
    for (double x : v) sum += x;
    const auto mid = v.begin() + long(v.size() / 2);
    std::nth_element(v.begin(), mid, v.end());
    double median = *mid;
    if (v.size() % 2 == 0) median = 0.5 * (median + *std::max_element(v.begin(), mid));
    j.set("min", *std::min_element(v.begin(), v.end()));
    j.set("max", *std::max_element(v.begin(), v.end()));
    j.set("mean", sum / double(v.size()));
    j.set("median", median);
    return j;
}

Json vec(const Eigen::Vector3d& p) { return Json(Json::Array{Json(p.x()), Json(p.y()), Json(p.z())}); }

int run(const std::vector<std::string>& args) {
    const Args a(args, {"out", "surface", "method", "segment", "min-area", "radius", "window-mm", "ring", "scalar-fields"}, {"json", "flip-normal"});
    if (a.positionals().size() != 1) throw UsageError("curvature needs exactly one INPUT file");
    const auto out = a.value("out");
    if (!out) throw UsageError("--out CURV.ply is required");
    const std::string method = a.valueOr("method", "surface");
    if (method != "surface" && method != "mesh")
        throw UsageError("option --method: expected surface or mesh, got '" + method + "'");
    if (method == "mesh" && a.has("surface")) throw UsageError("option --surface: not used with --method mesh");
    if (method != "mesh" && (a.has("window-mm") || a.has("radius")))
        throw UsageError(std::string("option --") + (a.has("radius") ? "radius" : "window-mm") + ": only used with --method mesh");
    SegmentationParams sp;
    bool segment = false;
    if (auto s = a.value("segment")) {
        // QUANTITY:THRESHOLD, QUANTITY one of H, K (|value| > t), +H, +K (> t), -H, -K (< -t).
        const auto colon = s->find(':');
        if (colon == std::string::npos) throw UsageError("option --segment: expected QUANTITY:THRESHOLD, e.g. H:0.1, got '" + *s + "'");
        std::string qn = s->substr(0, colon);
        sp.mode = ThresholdMode::AbsAbove;
        if (!qn.empty() && (qn[0] == '+' || qn[0] == '-')) {
            sp.mode = qn[0] == '+' ? ThresholdMode::Above : ThresholdMode::Below;
            qn = qn.substr(1);
        }
        if (qn == "H") sp.quantity = SegmentQuantity::Mean;
        else if (qn == "K") sp.quantity = SegmentQuantity::Gaussian;
        else throw UsageError("option --segment: quantity must be H, K, +H, -H, +K or -K, got '" + s->substr(0, colon) + "'");
        const auto [t, unused] = parsePair("segment", s->substr(colon + 1) + ",0", ',');
        (void)unused;
        if (!(t >= 0.0)) throw UsageError("option --segment: threshold must be >= 0, got '" + s->substr(colon + 1) + "'");
        sp.threshold = t;
        sp.minAreaMm2 = a.doubleOr("min-area", 0.0, 0.0, 1e12);
        sp.ringWidth = a.intOr("ring", sp.ringWidth, 1, 1000);
        segment = true;
    }
    const bool json = a.flag("json");
    CurvatureOptions opt;
    opt.flipNormal = a.flag("flip-normal");

    ProgressBar bar(!json);
    const std::string input = a.positionals()[0];
    const QuadGrid grid = loadGrid(input, &bar);
    const auto t0 = Clock::now();
    CurvatureField field;
    std::string source;
    if (method == "mesh") {
        MeshCurvatureParams mp;
        mp.radius = a.intOr("radius", mp.radius, 1, 100);
        mp.options = opt;
        mp.threads = 0;
        // The window: automatic from the scan's noise (default), a half-width in mm, or 0: the
        // (2 radius + 1)^2 adjacent knots.
        const std::string window = a.value("window-mm").value_or("auto");
        std::string how = "automatic window";
        if (window == "auto") {
            mp = meshCurvatureAuto(grid, mp);
        } else {
            const double w = a.doubleOr("window-mm", 0.0, 0.0, 1e6);
            if (w > 0.0) {
                mp = meshCurvatureWindow(grid, w, mp);
                how = "window +-" + window + " mm";
            } else {
                how = "adjacent knots";
            }
        }
        field = meshCurvature(grid, mp, &bar);
        const GridSpacing spacing = gridSpacing(grid);
        auto mm = [](double v) {
            char b[32];
            std::snprintf(b, sizeof b, "%.3g", v);
            return std::string(b);
        };
        source = "mesh quadric, " + how + ": radius " + std::to_string(mp.radius) + ", every " +
                 std::to_string(mp.rowStride) + " rows and " + std::to_string(mp.colStride) + " columns (+-" +
                 mm(mp.radius * mp.rowStride * spacing.acrossRowsMm) + " x +-" + mm(mp.radius * mp.colStride * spacing.alongRowMm) +
                 " mm; noise " + mm(gridNoiseMm(grid)) + " mm)";
    } else {
        SurfaceFit fit;
        if (auto sf = a.value("surface")) {
            fit = readSurfaceFile(*sf);
            if (fit.gridRows != grid.rows() || fit.gridCols != grid.cols())
                throw UsageError("option --surface: " + *sf + " was fitted to a " + std::to_string(fit.gridRows) + " x " +
                                 std::to_string(fit.gridCols) + " grid, but " + input + " gives " +
                                 std::to_string(grid.rows()) + " x " + std::to_string(grid.cols()));
            source = std::string(fitMethodName(fit.method)) + " surface from " + *sf;
        } else {
            fit = fitLeastSquares(grid, LsqFitParams{}, &bar);
            source = fit.message;
        }
        SurfaceCurvatureParams cp;
        cp.options = opt;
        cp.threads = 0;
        field = surfaceCurvatureAtKnots(fit, cp, false, &bar);
    }
    SegmentationResult seg;
    if (segment) seg = segmentByCurvature(field, sp, &bar);
    const double ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
    bar.finish();

    // Per-vertex properties; invalid vertices get 0 and curvature_valid = 0.
    const std::size_t n = field.size();
    auto scalar = [&](const char* name, auto get) {
        MeshScalar s{name, std::vector<float>(n, 0.0f)};
        for (std::size_t i = 0; i < n; ++i)
            if (field.valid[i]) s.values[i] = get(i);
        return s;
    };
    std::vector<MeshScalar> extra;
    extra.push_back(scalar("curvature_valid", [&](std::size_t) { return 1.0f; }));
    extra.push_back(scalar("K", [&](std::size_t i) { return field.gaussian[i]; }));
    extra.push_back(scalar("H", [&](std::size_t i) { return field.mean[i]; }));
    extra.push_back(scalar("k1", [&](std::size_t i) { return field.k1[i]; }));
    extra.push_back(scalar("k2", [&](std::size_t i) { return field.k2[i]; }));
    extra.push_back(scalar("shape_index", [&](std::size_t i) { return field.shapeIndexAt(i); }));
    extra.push_back(scalar("curvedness", [&](std::size_t i) { return field.curvednessAt(i); }));
    const char* axes[3] = {"x", "y", "z"};
    for (int d = 0; d < 3; ++d) {
        extra.push_back(scalar((std::string("dir1_") + axes[d]).c_str(), [&](std::size_t i) { return field.dir1[i][d]; }));
        extra.push_back(scalar((std::string("dir2_") + axes[d]).c_str(), [&](std::size_t i) { return field.dir2At(i)[d]; }));
    }
    for (int d = 0; d < 3; ++d)
        extra.push_back(scalar((std::string("normal_") + axes[d]).c_str(), [&](std::size_t i) { return field.normal[i][d]; }));
    if (segment) {
        MeshScalar r{"region", std::vector<float>(n, -1.0f)};
        for (std::size_t i = 0; i < n; ++i) r.values[i] = float(seg.labels[i]);
        extra.push_back(std::move(r));
    }
    writeMeshPly(grid, *out, extra);
    // The same values for CloudCompare / MeshLab: valid knots only, scalars as scalar_<name>.
    const auto scalarFields = a.value("scalar-fields");
    if (scalarFields) {
        std::vector<MeshScalar> fields;
        for (const MeshScalar& m : extra)
            if (m.name != "curvature_valid") fields.push_back(m);
        writeScalarFieldPly(grid, fields, *scalarFields);
    }

    if (json) {
        Json j = Json::object();
        j.set("input", input);
        j.set("method", method);
        j.set("source", source);
        j.set("rows", grid.rows());
        j.set("cols", grid.cols());
        j.set("valid_vertices", field.validCount());
        j.set("K", stats(field.gaussian, field.valid));
        j.set("H", stats(field.mean, field.valid));
        j.set("normal", opt.flipNormal ? "-(Su x Sv)" : "Su x Sv");
        if (segment) {
            Json regs = Json::array();
            for (const auto& r : seg.regions) {
                Json o = Json::object();
                o.set("id", r.id);
                o.set("position_mm", vec(r.position));
                o.set("centroid_mm", vec(r.centroid));
                o.set("apex_mm", vec(r.apex));
                o.set("area_mm2", r.areaMm2);
                o.set("height_mm", r.hasHeight ? Json(r.heightMm) : Json());
                o.set("knots", r.knotCount);
                o.set("peak", r.peakValue);
                o.set("mean", r.meanValue);
                regs.push(std::move(o));
            }
            Json s = Json::object();
            s.set("quantity", sp.quantity == SegmentQuantity::Mean ? "H" : "K");
            s.set("mode", sp.mode == ThresholdMode::AbsAbove ? "abs_above" : sp.mode == ThresholdMode::Above ? "above" : "below");
            s.set("threshold", sp.threshold);
            s.set("selected_knots", seg.selectedKnots);
            s.set("regions", std::move(regs));
            j.set("segmentation", std::move(s));
        }
        j.set("time_ms", ms);
        j.set("output", *out);
        std::cout << j.dump() << std::endl;
    } else {
        std::cerr << input << ": curvature (" << source << ") at " << field.validCount() << " of " << n << " knots";
        if (segment) std::cerr << ", " << seg.regions.size() << " region(s)";
        std::cerr << "; " << ms << " ms -> " << *out << "\n";
    }
    return 0;
}

}  // namespace

QS_CLI_COMMAND("curvature",
               "curvature INPUT --out CURV.ply [--surface SURFACE.json] [--method surface|mesh] [--radius N] [--window-mm MM|auto (mesh: the quadric window's half-width; 0 = adjacent knots)] "
               "[--segment H:T|K:T|+H:T|-H:T|+K:T|-K:T] [--min-area MM2] [--ring N] [--flip-normal] "
               "[--scalar-fields CC.ply (CloudCompare/MeshLab scalar fields)] [--json]",
               run);

}  // namespace qs::cli
