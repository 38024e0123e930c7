// quadscan-cli merge: registered grid meshes of several passes / sensors into one triangle mesh
// (core/mesh/MeshMerge.h; docs/merge.md).

#include "app/cli/Args.h"
#include "app/cli/Commands.h"
#include "app/cli/GridInput.h"
#include "app/cli/ProgressBar.h"
#include "app/cli/TransformFile.h"

#include "core/common/Error.h"
#include "core/common/Json.h"
#include "core/io/TriangleMeshWriters.h"
#include "core/mesh/MeshMerge.h"
#include "core/registration/GridIcp.h"

#include <chrono>
#include <ctime>
#include <iostream>

namespace qs::cli {
namespace {

using Clock = std::chrono::steady_clock;

std::vector<std::string> splitList(const std::string& text) {
    std::vector<std::string> out;
    std::size_t start = 0;
    while (true) {
        const std::size_t comma = text.find(',', start);
        out.push_back(text.substr(start, comma == std::string::npos ? std::string::npos : comma - start));
        if (comma == std::string::npos) break;
        start = comma + 1;
    }
    return out;
}

int run(const std::vector<std::string>& args) {
    const Args a(args, {"out", "transforms", "overlap", "normal-angle", "seam-gap"}, {"register", "close-gaps", "ascii", "json"});
    const std::vector<std::string>& paths = a.positionals();
    if (paths.empty()) throw UsageError("merge needs at least one INPUT");
    const auto out = a.value("out");
    if (!out) throw UsageError("merge needs --out MERGED.ply|.stl|.obj");
    if (!meshFileFormatFromPath(*out)) throw UsageError("--out " + *out + ": unknown mesh format (use .ply, .stl or .obj)");
    MergeParams mp;
    mp.overlapDistanceMm = a.doubleOr("overlap", mp.overlapDistanceMm, 1e-9, 1e9);
    mp.normalAngleDeg = a.doubleOr("normal-angle", mp.normalAngleDeg, 1e-6, 90.0);
    mp.seamMaxGapMm = a.doubleOr("seam-gap", mp.seamMaxGapMm, 1e-9, 1e9);
    mp.closeGapsWithNurbs = a.flag("close-gaps");
    const bool json = a.flag("json");

    std::vector<Eigen::Isometry3d> poses(paths.size(), Eigen::Isometry3d::Identity());
    if (auto t = a.value("transforms")) {
        const std::vector<std::string> files = splitList(*t);
        if (files.size() != paths.size())
            throw UsageError("--transforms: " + std::to_string(files.size()) + " file(s) for " + std::to_string(paths.size()) +
                             " inputs (give one 4 x 4 pose per input, comma separated)");
        for (std::size_t i = 0; i < files.size(); ++i) poses[i] = readRigidTransform(files[i]);
    }

    ProgressBar bar(!json);
    std::vector<MergeInput> inputs(paths.size());
    for (std::size_t i = 0; i < paths.size(); ++i) {
        inputs[i].grid = loadGrid(paths[i], &bar);
        inputs[i].pose = poses[i];
        if (inputs[i].grid.validCount() == 0) throw FormatError(paths[i], "", "the input has no valid point to merge");
    }

    Json registration = Json::array();
    if (a.flag("register")) {
        for (std::size_t i = 1; i < inputs.size(); ++i) {
            const Eigen::Isometry3d init = inputs[0].pose.inverse() * inputs[i].pose;
            const RegistrationResult r = registerGrids(inputs[i].grid, inputs[0].grid, init, IcpParams{}, &bar);
            const bool use = r.stop == RegistrationResult::Stop::Converged || r.stop == RegistrationResult::Stop::MaxIterations;
            if (use) inputs[i].pose = inputs[0].pose * r.transform;
            else if (!json) {
                bar.breakLine();
                std::cerr << "merge: registering " << paths[i] << " against " << paths[0] << ": " << stopReasonName(r.stop)
                          << "; its given pose is kept\n";
            }
            registration.push(Json::Object{{"input", Json(paths[i])},
                                           {"stop_reason", Json(stopReasonName(r.stop))},
                                           {"rms", Json(r.rmsMm)},
                                           {"fitness", Json(r.fitness)},
                                           {"iterations", Json(r.iterations)},
                                           {"pose_updated", Json(use)}});
        }
    }

    const auto t0 = Clock::now();
    const std::clock_t c0 = std::clock();
    const MergeResult m = mergeMeshes(inputs, mp, &bar);
    const double ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
    // CPU time as well: on a shared machine the wall time mostly measures the other processes.
    const double cpuMs = 1000.0 * double(std::clock() - c0) / double(CLOCKS_PER_SEC);
    bar.finish();
    if (m.stop != MergeResult::Stop::Completed) {
        std::cerr << "merge: " << mergeStopName(m.stop) << "\n";
        return 1;
    }
    std::vector<VertexScalar> scalars(3);
    scalars[0].name = "part";
    scalars[0].type = inputs.size() <= 256 ? VertexScalar::Type::UInt8 : VertexScalar::Type::Int32;
    scalars[0].values.assign(m.part.begin(), m.part.end());
    scalars[1].name = "weight";
    scalars[1].values.assign(m.weight.begin(), m.weight.end());
    scalars[2].name = "synthetic";
    scalars[2].type = VertexScalar::Type::UInt8;
    scalars[2].values.assign(m.synthetic.begin(), m.synthetic.end());
    writeTriangleMesh(m.mesh, *out, scalars, a.flag("ascii"));
    for (std::size_t i = 0; i < m.parts.size(); ++i)
        if (m.parts[i].gapFitFailed) std::cerr << "merge: " << paths[i] << ": gap closing skipped: " << m.parts[i].gapFitMessage << "\n";

    if (json) {
        Json parts = Json::array();
        for (std::size_t i = 0; i < m.parts.size(); ++i) {
            const MergePartStats& s = m.parts[i];
            parts.push(Json::Object{{"input", Json(paths[i])},
                                    {"knots", Json(s.knots)},
                                    {"overlap_knots", Json(s.overlapKnots)},
                                    {"overlap_fraction", Json(s.overlapFraction)},
                                    {"duplicates_removed", Json(s.duplicatesRemoved)},
                                    {"triangles_kept", Json(s.keptTriangles)},
                                    {"flipped", Json(s.flipped)},
                                    {"gap_knots_filled", Json(s.gapKnotsFilled)}});
        }
        Json j = Json::object();
        j.set("out", *out);
        j.set("parts", Json(inputs.size()));
        j.set("part_stats", parts);
        if (a.flag("register")) j.set("registration", registration);
        j.set("vertices", m.mesh.vertices.size());
        j.set("triangles", m.mesh.faces.size());
        j.set("duplicates_removed", m.duplicatesRemoved());
        j.set("seams", m.seams);
        j.set("seam_triangles", m.seamTriangles);
        j.set("boundary_edges", m.boundaryEdges);
        j.set("holes_left", m.holes);
        std::size_t synthetic = 0;
        for (std::uint8_t f : m.synthetic) synthetic += f;
        j.set("synthetic_vertices", synthetic);
        j.set("stop_reason", mergeStopName(m.stop));
        j.set("time_ms", ms);
        j.set("cpu_ms", cpuMs);
        std::cout << j.dump() << std::endl;
    } else {
        std::cerr << "merge: " << inputs.size() << " parts -> " << m.mesh.vertices.size() << " vertices, "
                  << m.mesh.faces.size() << " triangles (" << m.duplicatesRemoved() << " duplicate knots removed, "
                  << m.seamTriangles << " seam triangles, " << m.holes << " holes left), " << ms << " ms -> " << *out << "\n";
    }
    return 0;
}

}  // namespace

QS_CLI_COMMAND("merge",
               "merge INPUT... --out MERGED.ply|.stl|.obj [--transforms T1.txt,T2.txt,...] [--register] [--overlap MM] "
               "[--normal-angle DEG] [--seam-gap MM] [--close-gaps] [--ascii] [--json]",
               run);

}  // namespace qs::cli
