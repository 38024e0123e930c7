#include "core/mesh/MeshPass.h"

#include "core/mesh/GapClosing.h"
#include "core/mesh/GridTriangulation.h"

#include <algorithm>

namespace qs {

MeshResult meshPass(const ScanPass& pass, const MesherParams& params, ProgressSink* progress) {
    MeshResult result;
    meshPass(pass, params, result, progress);
    return result;
}

void meshPass(const ScanPass& pass, const MesherParams& params, MeshResult& result, ProgressSink* progress) {
    ColumnLayout layout = ColumnLayout::fromPass(pass, params);
    QuadMesher mesher(params, layout, std::move(result.grid));
    std::vector<std::array<std::uint32_t, 4>> quadStorage = std::move(result.quads);
    result = MeshResult{};
    result.layout = layout;
    // Every row is written once anyway: reserve without pre-touching.
    mesher.reserve(int(pass.lines.size()), false);
    const std::size_t n = pass.lines.size();
    const std::size_t every = std::max<std::size_t>(1, n / 100);
    for (std::size_t i = 0; i < n; ++i) {
        if (i % every == 0) {
            if (isCancelled(progress)) {
                result.stop = MeshResult::Stop::Cancelled;
                break;
            }
            reportProgress(progress, double(i) / double(n), "meshing");
        }
        mesher.push(pass.lines[i]);
    }
    mesher.finish();
    result.stats = mesher.stats();
    result.gaps = mesher.takeGaps();
    result.grid = mesher.takeGrid();
    if (result.stop == MeshResult::Stop::Cancelled) return;
    reportProgress(progress, 1.0, "meshing");

    if (params.fillGapsMaxKnots > 0) {
        const GapClosingResult closed =
            closeGaps(result.grid, result.gaps, params.fillGapsMaxKnots, params.filledKnotWeight);
        result.gapsClosed = closed.gapsClosed;
        result.knotsFilled = closed.knotsFilled;
    }
    if (params.smoothing.iterations > 0) {
        result.smoothing = smoothGrid(result.grid, params.smoothing, progress);
        if (result.smoothing.cancelled) {
            result.stop = MeshResult::Stop::Cancelled;
            return;
        }
    }
    if (params.buildQuads) {
        result.quads = std::move(quadStorage);
        quadFaces(result.grid, result.quads);
    }
}

}  // namespace qs
