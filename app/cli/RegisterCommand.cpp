// quadscan-cli register: rigid ICP alignment of two scans (Teutsch et al. 2005, 3.4, eq. 2).

#include "app/cli/Args.h"
#include "app/cli/Commands.h"
#include "app/cli/ProgressBar.h"
#include "app/cli/TransformFile.h"

#include "core/common/Error.h"
#include "core/common/Json.h"
#include "core/io/InputLoader.h"
#include "core/mesh/MeshPass.h"
#include "core/registration/GridIcp.h"

#include <chrono>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <sstream>

namespace qs::cli {
namespace {

using Clock = std::chrono::steady_clock;

/// Any input `mesh` reads, as a grid (scans are meshed with default parameters, first pass), or the
/// points of an unstructured cloud/mesh (PLY, STL, OBJ, XYZ), which only --method kdtree can use.
struct RegisterInput {
    QuadGrid grid;
    bool unstructured = false;
    std::vector<Eigen::Vector3f> cloud;
    std::string format;
};

RegisterInput loadInput(const std::string& path, const ReadOptions& ro) {
    LoadedInput in = loadAnyInput(path, ro);
    RegisterInput r;
    r.format = in.formatName();
    if (in.hasCloud) {
        if (in.cloud.points.empty()) throw FormatError(path, "", "the " + r.format + " holds no point to register");
        r.unstructured = true;
        r.cloud = std::move(in.cloud.points);
        return r;
    }
    if (in.hasMesh) {
        r.grid = std::move(in.mesh.grid);
        return r;
    }
    if (in.passes.empty() || in.passes[0].lines.empty()) throw FormatError(path, "", "the file holds no scanline to register");
    MesherParams mp;
    mp.fillGapsMaxKnots = 0;
    r.grid = meshPass(in.passes[0], mp).grid;
    if (r.grid.validCount() == 0) throw FormatError(path, "", "the scan has no valid point to register");
    return r;
}

std::vector<Eigen::Vector3f> validPoints(const QuadGrid& g) {
    std::vector<Eigen::Vector3f> p;
    p.reserve(g.validCount());
    for (std::size_t i = 0; i < g.knotCount(); ++i)
        if (g.validity()[i]) p.push_back(g.positions()[i]);
    return p;
}

int run(const std::vector<std::string>& args) {
    const Args a(args, {"init", "out", "method", "max-distance", "max-iterations", "metric", "unit-scale"}, {"json"});
    if (a.positionals().size() != 2) throw UsageError("register needs exactly two inputs: SOURCE TARGET");
    const std::string srcPath = a.positionals()[0], tgtPath = a.positionals()[1];
    const std::string method = a.valueOr("method", "grid");
    if (method != "grid" && method != "kdtree") throw UsageError("option --method: expected grid or kdtree, got '" + method + "'");
    IcpParams p;
    p.maxDistanceMm = a.doubleOr("max-distance", p.maxDistanceMm, 1e-9, 1e9);
    p.maxIterations = a.intOr("max-iterations", p.maxIterations, 1, 1'000'000);
    const std::string metric = a.valueOr("metric", "plane");
    if (metric == "point") p.metric = IcpParams::Metric::PointToPoint;
    else if (metric != "plane") throw UsageError("option --metric: expected plane or point, got '" + metric + "'");
    ReadOptions ro;
    ro.unitScaleToMm = a.doubleOr("unit-scale", ro.unitScaleToMm, 1e-9, 1e9);
    const Eigen::Isometry3d init = a.has("init") ? readRigidTransform(*a.value("init")) : Eigen::Isometry3d::Identity();
    const bool json = a.flag("json");

    const RegisterInput source = loadInput(srcPath, ro);
    const RegisterInput target = loadInput(tgtPath, ro);
    for (const RegisterInput* in : {&source, &target})
        if (method == "grid" && in->unstructured)
            throw UsageError((in == &source ? srcPath : tgtPath) + " is an unstructured " + in->format +
                             " (no scan grid to search in): register it with --method kdtree");
    ProgressBar bar(!json);
    const auto points = [](const RegisterInput& in) { return in.unstructured ? in.cloud : validPoints(in.grid); };
    const auto t0 = Clock::now();
    const RegistrationResult r = method == "grid" ? registerGrids(source.grid, target.grid, init, p, &bar)
                                                  : registerClouds(points(source), points(target), init, p, &bar);
    const double ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
    bar.finish();
    if (auto out = a.value("out")) writeRigidTransform(*out, r.transform);

    if (json) {
        Json m = Json::array();
        for (int i = 0; i < 4; ++i) {
            Json row = Json::array();
            for (int j = 0; j < 4; ++j) row.push(r.transform.matrix()(i, j));
            m.push(row);
        }
        Json j = Json::object();
        j.set("source", srcPath);
        j.set("target", tgtPath);
        j.set("method", method);
        j.set("transform", m);
        j.set("rms", r.rmsMm);
        j.set("fitness", r.fitness);
        j.set("iterations", r.iterations);
        j.set("stop_reason", stopReasonName(r.stop));
        j.set("correspondences", r.correspondences);
        j.set("degenerate", r.degenerate);
        j.set("time_ms", ms);
        std::cout << j.dump() << std::endl;
    } else {
        std::cerr << srcPath << " -> " << tgtPath << " (" << method << "): " << stopReasonName(r.stop) << " after "
                  << r.iterations << " iterations, rms " << r.rmsMm << " mm, fitness " << r.fitness
                  << (r.degenerate ? " (degenerate geometry)" : "") << ", " << ms << " ms\n";
        std::cout << std::setprecision(17);
        for (int i = 0; i < 4; ++i)
            std::cout << r.transform.matrix()(i, 0) << ' ' << r.transform.matrix()(i, 1) << ' ' << r.transform.matrix()(i, 2)
                      << ' ' << r.transform.matrix()(i, 3) << '\n';
    }
    // A registration that found no overlap is a result, not a crash, but scripts must notice it.
    return r.stop == RegistrationResult::Stop::NoOverlap || r.stop == RegistrationResult::Stop::Cancelled ? 1 : 0;
}

}  // namespace

QS_CLI_COMMAND("register",
               "register SOURCE TARGET [--init T0.txt] [--out T.txt] [--method grid|kdtree] [--metric plane|point] "
               "[--max-distance MM] [--max-iterations N] [--unit-scale S] [--json]",
               run);

}  // namespace qs::cli
