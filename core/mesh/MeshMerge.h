#pragma once
/// \file MeshMerge.h
/// Merging registered grid meshes of several passes / sensors into one triangle mesh (Teutsch et al.
/// 2005, 3.4 and its future work; the overlap removal and seam zipper follow Turk & Levoy 1994,
/// "Zippered polygon meshes from range images", simplified to a grid's regular structure):
///
/// 1. Each part is triangulated on its grid (triangulateGrid) and moved into the common frame.
/// 2. Overlap: a knot of part B whose closest point on part A's triangles is within
///    overlapDistanceMm, with normal lines within normalAngleDeg, is a duplicate measurement of A's
///    surface. Of the two, the better-weighted one is kept (weights averaged over a small grid window,
///    so the decision follows regions, not single noisy knots; a tie goes to the earlier input) and
///    the other knot is dropped with every triangle on it. The grid triangles inside each part stay
///    exactly as triangulateGrid made them.
/// 3. Seam: the border loops of the kept regions of two parts that lie within seamMaxGapMm of each
///    other are zipped with a strip of triangles (shortest-diagonal walk along both borders), so the
///    seam has neither a hole nor a doubled layer.
/// The parts' windings are made consistent with part 0 through the overlaps before stitching.

#include "core/common/ProgressSink.h"
#include "core/mesh/GridTriangulation.h"
#include "core/mesh/QuadGrid.h"
#include "core/scene/TriangleMesh.h"

#include <Eigen/Geometry>

#include <cstdint>
#include <string>
#include <vector>

namespace qs {

/// One registered part: its grid (knot positions in the part's own frame, mm; weights in [0, 1] from
/// QuadGrid::weight are the measurement quality) and the rigid pose mapping that frame into the common
/// frame.
struct MergeInput {
    QuadGrid grid;
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
};

struct MergeParams {
    /// A knot closer than this (mm, > 0) to another part's surface is a duplicate of it. Default 1 mm:
    /// a few times the noise of a laser line sensor, below the size of the features it resolves.
    double overlapDistanceMm = 1.0;
    /// Largest angle (degrees, in (0, 90]) between the normal lines of a knot and the other part's
    /// triangle for a duplicate; orientation is ignored (parts may be wound either way). Default 45.
    double normalAngleDeg = 45.0;
    /// Largest distance (mm, > 0) across a seam between the borders of two kept regions that is
    /// bridged with seam triangles. Should exceed overlapDistanceMm plus a knot spacing. Default 3 mm.
    double seamMaxGapMm = 3.0;
    /// Half width (knots, >= 0) of the grid window over which the knot weights are averaged before the
    /// keep/drop decision (0 = each knot's own weight). Default 2 (5 x 5 window).
    int weightWindowKnots = 2;
    /// Weights differing by at most this are a tie (the earlier input wins). Default 1e-4.
    double weightTieTolerance = 1e-4;
    /// Parts whose median edge length or bounding-box diagonal differ by more than this factor (> 1)
    /// are taken to be in different units and rejected (InvalidArgument). 0 = no check. Default 100.
    double maxScaleRatio = 100.0;
    /// Optional gap closing (the paper's future work): gaps of a part (invalid knots with gap id >= 0,
    /// i.e. inside its scanned region) of at most maxGapKnots knots are evaluated on a least-squares
    /// B-spline surface fitted to the part's grid (fitLeastSquares, weight 0 at the gap, default
    /// LsqFitParams); each such knot whose surface point has no other part's surface within
    /// overlapDistanceMm becomes a vertex with weight 0 and synthetic = 1. Off by default.
    bool closeGapsWithNurbs = false;
    /// Largest gap (knots, >= 1) closed with the surface. Default 2000.
    int maxGapKnots = 2000;
    /// Triangulation of each part on its grid. The shadowed-edge test is skipped for a grid with a row
    /// of unknown laser geometry (GridRowInfo::lineId < 0: grids read from mesh files, range images).
    TriangulationParams triangulation{};
};

/// Per-part statistics.
struct MergePartStats {
    /// Valid knots used by the part's triangulation (the part's candidate vertices).
    std::size_t knots = 0;
    /// Of these, knots within overlapDistanceMm of another part's surface (normal test passed).
    std::size_t overlapKnots = 0;
    /// Knots dropped because another part measured the same surface with a better weight.
    std::size_t duplicatesRemoved = 0;
    /// Triangles of the part's grid triangulation, and those kept in the result.
    std::size_t gridTriangles = 0;
    std::size_t keptTriangles = 0;
    /// overlapKnots / knots (0 for an empty part).
    double overlapFraction = 0.0;
    /// The part's winding was reversed to agree with part 0.
    bool flipped = false;
    /// Knots filled from the NURBS surface (closeGapsWithNurbs), and whether the fit failed (then
    /// nothing was filled; gapFitMessage says why).
    std::size_t gapKnotsFilled = 0;
    bool gapFitFailed = false;
    std::string gapFitMessage;
};

struct MergeResult {
    enum class Stop { Completed, Cancelled };
    Stop stop = Stop::Completed;
    /// The merged mesh in the common frame, mm. Vertices are the kept knots used by a triangle.
    TriangleMesh mesh;
    /// Per vertex: the input index it comes from, its knot index (row-major) in that grid, its weight
    /// (QuadGrid::weight), and 1 when it was not measured (a knot the mesher's gap closing
    /// interpolated: valid with gapId >= 0), else 0.
    std::vector<std::uint32_t> part;
    std::vector<std::uint32_t> knot;
    std::vector<float> weight;
    std::vector<std::uint8_t> synthetic;
    std::vector<MergePartStats> parts;
    /// Triangles added across the seams.
    std::size_t seamTriangles = 0;
    /// Seams zipped (one per pair of facing border chains or loops).
    std::size_t seams = 0;
    /// Open border of the result: boundary edges and holes (loops besides each component's outer
    /// border), see MeshBoundary.
    std::size_t boundaryEdges = 0;
    std::size_t holes = 0;
    /// Sum of duplicatesRemoved over the parts.
    std::size_t duplicatesRemoved() const noexcept;
};

/// "completed", "cancelled".
const char* mergeStopName(MergeResult::Stop stop) noexcept;

/// Merges the registered parts (see the file comment). Throws InvalidArgument for no input, a part
/// without a triangle (index named), a pose that is not a finite rigid motion, parameters outside
/// their ranges, more than 2^32 vertices, or parts in apparently different units (maxScaleRatio).
/// Progress stage "merging"; cancel is polled per part and phase (the result then holds nothing
/// but stop = Cancelled). Cost: O(knots * candidate triangles per hash cell) for the overlap test.
MergeResult mergeMeshes(const std::vector<MergeInput>& inputs, const MergeParams& params,
                        ProgressSink* progress = nullptr);

}  // namespace qs
