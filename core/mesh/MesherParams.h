#pragma once
/// \file MesherParams.h
/// Parameters of the grid-projection quad mesher (QuadMesher, meshPass). Defaults are those of
/// the CLI: no gap filling and no smoothing unless asked.

#include "core/mesh/LaplacianSmoothing.h"

namespace qs {

/// Where the batch mesher takes the column angle range from.
enum class ThetaRange {
    /// [theta_min, theta_max] over all points of the pass (the paper's choice, batch default).
    FromData,
    /// The sensor's fan range (SensorModel::fanMinDeg/fanMaxDeg), as the streaming mesher does.
    FromSensor,
};

struct MesherParams {
    /// Number of grid columns. 0 = the input's points per line: SensorModel::nominalPointsPerLine
    /// (streaming), else the longest line of the pass, or ScanPass::gridCols when organized.
    int cols = 0;
    /// Two consecutive points of a line are bridged (knots between them interpolated) only when
    /// their distance is at most maxGapFactor * expected spacing; otherwise the knots between them
    /// are invalid. With the default 3, one dropped point (2x spacing) is bridged even on a part
    /// of the line sampled 1.5x sparser than its median; a depth jump or a hole is not.
    /// Must be > 0.
    double maxGapFactor = 3.0;
    /// Expected point spacing in mm. 0 (default) = per line, the median length of up to 64
    /// evenly sampled consecutive-point segments of that line (robust against holes and jumps,
    /// adapts to the stand-off distance, O(1) per line beyond the sampling). > 0 = fixed value.
    double nominalSpacingMm = 0.0;
    /// Batch only: column angle range (streaming always uses the sensor's fan range).
    ThetaRange thetaRange = ThetaRange::FromData;
    /// Gaps of at most this many knots are closed by linear interpolation after meshing
    /// (closeGaps). 0 = no gap closing. Also defines Gap::closable. Must be >= 0.
    int fillGapsMaxKnots = 0;
    /// Weight given to knots filled by gap closing (they are interpolated, not measured).
    float filledKnotWeight = 0.5f;
    /// Smoothing after gap closing (iterations = 0: none).
    SmoothingParams smoothing;
    /// Streaming: rows reserved (and pre-touched) up front so that push() never reallocates nor
    /// page-faults the grid before that many rows, with gap-tracker tables for 8 runs of invalid
    /// knots per row (set it to the expected scan length for flat latency). 0 = grow on demand.
    int reserveRows = 0;
    /// Batch: build MeshResult::quads (faces over cells with 4 valid knots).
    bool buildQuads = true;
};

}  // namespace qs
