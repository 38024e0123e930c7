#pragma once
/// \file MeshPass.h
/// Batch meshing of a whole pass: the streaming QuadMesher over all lines (same code path),
/// then gap closing, smoothing and the quad faces.

#include "core/common/ProgressSink.h"
#include "core/mesh/Gap.h"
#include "core/mesh/MesherParams.h"
#include "core/mesh/QuadGrid.h"
#include "core/mesh/QuadMesher.h"
#include "core/scan/ScanPass.h"

#include <array>
#include <cstdint>
#include <vector>

namespace qs {

struct MeshResult {
    enum class Stop { Completed, Cancelled };
    /// Completed, or Cancelled (then the grid holds the rows meshed so far, finished, and no
    /// post-processing was applied).
    Stop stop = Stop::Completed;
    QuadGrid grid;
    /// Final gap report (closed gaps flagged closed = true).
    std::vector<Gap> gaps;
    /// Quad faces over cells with 4 valid knots: knot indices (row-major) wound towards the sensor
    /// (quadFaces, FaceOrientation.h). Empty unless MesherParams::buildQuads.
    std::vector<std::array<std::uint32_t, 4>> quads;
    ColumnLayout layout;
    MesherStats stats;
    int gapsClosed = 0;
    std::size_t knotsFilled = 0;
    SmoothingResult smoothing;
};

/// Meshes `pass` (Teutsch et al. 2005, 3.3). Throws InvalidArgument for an empty pass or
/// unusable parameters, naming the value. Progress stages: "meshing", "smoothing".
MeshResult meshPass(const ScanPass& pass, const MesherParams& params, ProgressSink* progress = nullptr);
/// Same into `result`, reusing the storage of its grid and face list from a previous call
/// (repeated passes of similar size then neither allocate nor take first-touch page faults);
/// every field of `result` is overwritten. Same exceptions; on an exception `result` is left
/// valid but unspecified.
void meshPass(const ScanPass& pass, const MesherParams& params, MeshResult& result,
              ProgressSink* progress = nullptr);

}  // namespace qs
