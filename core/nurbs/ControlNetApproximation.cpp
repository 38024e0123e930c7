#include "core/nurbs/ControlNetApproximation.h"

#include "core/common/Error.h"
#include "core/common/MemoryAdvice.h"
#include "core/nurbs/GridParameterisation.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>

namespace qs {

SurfaceFit approximateControlNet(const QuadGrid& grid, const ControlNetParams& params, ProgressSink* progress) {
    if (params.degreeU < 1 || params.degreeV < 1 || params.degreeU > KnotVector::kMaxDegree ||
        params.degreeV > KnotVector::kMaxDegree)
        throw InvalidArgument("control-net approximation: degrees must be in [1, " +
                              std::to_string(KnotVector::kMaxDegree) + "], got " + std::to_string(params.degreeU) +
                              ", " + std::to_string(params.degreeV));
    if (grid.validCount() == 0) throw InvalidArgument("control-net approximation: the grid has no valid knot");
    reportProgress(progress, 0.0, "control-net approximation");
    const GridParameters gp = gridParameters(grid);
    const int rows = grid.rows(), cols = grid.cols();
    const int p = std::min(params.degreeU, rows - 1), q = std::min(params.degreeV, cols - 1);
    KnotVector ku = KnotVector::averaging(p, gp.rowParams);
    KnotVector kv = KnotVector::averaging(q, gp.colParams);

    SurfaceFit fit;
    fit.method = FitMethod::ControlNet;
    fit.gridRows = rows;
    fit.gridCols = cols;
    const std::size_t n = grid.knotCount();
    // reserve + push_back: each array is written once (value-initialising 2 M poles first was a
    // second pass over 72 MB).
    std::vector<Eigen::Vector3d> poles;
    std::vector<double> weights;
    poles.reserve(n);
    weights.reserve(n);
    fit.knotMask.clear();
    fit.knotMask.reserve(n);
    adviseHugePages(poles.data(), n * sizeof(Eigen::Vector3d));
    adviseHugePages(weights.data(), n * sizeof(double));
    adviseHugePages(fit.knotMask.data(), n);
    const auto& pos = grid.positions();
    const auto& w = grid.weights();
    const auto& valid = grid.validity();
    for (std::size_t i = 0; i < n; ++i) {
        const bool finite = pos[i].allFinite();
        const bool ok = valid[i] && finite && std::isfinite(w[i]) && (!params.useKnotWeights || w[i] > 0.0f);
        poles.push_back(finite ? Eigen::Vector3d(pos[i].cast<double>()) : Eigen::Vector3d::Zero());
        weights.push_back(ok ? (params.useKnotWeights ? double(std::min(w[i], 1.0f)) : 1.0) : 0.0);
        fit.knotMask.push_back(ok ? 1 : 0);
    }
    fit.surface = NurbsSurface(std::move(ku), std::move(kv), std::move(poles), std::move(weights));
    fit.rowParams.resize(std::size_t(rows));
    fit.colParams.resize(std::size_t(cols));
    for (int r = 0; r < rows; ++r) fit.rowParams[std::size_t(r)] = fit.surface.knotsU().greville(r);
    for (int c = 0; c < cols; ++c) fit.colParams[std::size_t(c)] = fit.surface.knotsV().greville(c);
    fit.spanMask = fit.surface.spanSupport();
    reportProgress(progress, 0.5, "control-net approximation");
    measureDeviation(grid, fit);
    fit.stop = FitStop::Done;
    fit.message = "control net " + std::to_string(rows) + " x " + std::to_string(cols) + ", degree (" +
                  std::to_string(p) + ", " + std::to_string(q) + ")";
    reportProgress(progress, 1.0, "control-net approximation");
    return fit;
}

}  // namespace qs
