#pragma once
/// \file ScanPlan.h
/// A scan plan: the list of passes the session executes (Teutsch et al. 2005, section 3: the
/// object is rotated, then translated past the sensors; repeated until the surface is covered).
/// Saved as JSON (see docs/session.md for the schema); loading validates every field and names
/// the JSON path and value of anything wrong.

#include "core/preprocess/ScanlinePreprocess.h"

#include <map>
#include <string>
#include <vector>

namespace qs {

class Json;

enum class SweepMode {
    StepAndShoot,  ///< move to each position, settle, capture one scanline per sensor
    Continuous     ///< constant velocity; capture at positions every captureSpacingMm
};

struct LaserSettings {
    bool enabled = true;
    double powerPercent = 100.0;  ///< (0, 100]
    double exposureMs = 5.0;      ///< camera exposure, > 0
};

/// Mesher settings for one pass (see core/mesh for their meaning).
struct PassMesherSettings {
    int cols = 0;               ///< grid columns; 0 = the sensor's nominal points per line
    double maxGapFactor = 3.0;  ///< > 1: bracketing points farther apart than this x spacing leave a dummy knot
    int fillGapsKnots = 0;      ///< close gaps up to this many knots by interpolation; 0 = off
};

struct PassPlan {
    std::string name;
    double rotationDeg = 0.0;         ///< rotary axis position during the pass
    std::string sweepAxis = "X";      ///< linear axis that sweeps
    double startMm = 0.0;             ///< sweep start position
    double endMm = 100.0;             ///< sweep end position (may be < start: sweeps backwards)
    SweepMode mode = SweepMode::StepAndShoot;
    double stepMm = 0.5;              ///< step-and-shoot spacing, > 0
    double velocityMmS = 10.0;        ///< continuous mode velocity, > 0
    double captureSpacingMm = 0.5;    ///< continuous mode capture spacing, > 0
    std::map<std::string, double> fixedAxesMm;  ///< other axes held at a position during the pass
    std::vector<int> sensors{0};      ///< sensor indices (0-based), non-empty, unique
    LaserSettings laser;
    PassMesherSettings mesher;
    /// Scanline pre-processing before the mesher (core/preprocess; all steps off by default).
    /// JSON "preprocess": {"weights", "outliers", "smooth", "smooth_tolerance_mm", "resample",
    /// "resample_spacing_mm", "max_deviation_mm"} (see docs/session.md); the journal keeps the raw
    /// scanlines, only the meshes see the pre-processed ones.
    PreprocessParams preprocess;

    /// Number of capture positions of the sweep (both ends included).
    int captureCount() const;
    /// Sweep position of capture i (0-based), mm.
    double capturePositionMm(int i) const;
};

struct ScanPlan {
    static constexpr int kVersion = 1;
    std::string name = "plan";
    std::vector<PassPlan> passes;
};

/// Parameters of generateScanPlan: `rotations` passes at rotation steps of `rotationStepDeg`
/// starting at `firstRotationDeg`, each sweeping `sweepAxis` from startMm to endMm at stepMm.
struct PlanGeneratorParams {
    int rotations = 8;
    double firstRotationDeg = 0.0;
    double rotationStepDeg = 45.0;
    std::string sweepAxis = "X";
    double startMm = 0.0;
    double endMm = 120.0;
    double stepMm = 0.2;
    SweepMode mode = SweepMode::StepAndShoot;
    double velocityMmS = 10.0;
    std::vector<int> sensors{0};
    PassMesherSettings mesher;
};

/// e.g. {8, 0, 45, "X", 0, 120, 0.2}: "8 rotations of 45 degrees, sweep 0 to 120 mm at 0.2 mm".
ScanPlan generateScanPlan(const PlanGeneratorParams& params);

/// Throws InvalidArgument naming the pass and field ("passes[2].step_mm: must be > 0, got -1").
void validateScanPlan(const ScanPlan& plan);

Json scanPlanToJson(const ScanPlan& plan);
/// Parses and validates; errors (FormatError) name `source`, the JSON path and the bad value.
ScanPlan scanPlanFromJson(const Json& json, const std::string& source = "<plan>");
ScanPlan loadScanPlan(const std::string& path);
void saveScanPlan(const std::string& path, const ScanPlan& plan);

const char* sweepModeName(SweepMode mode) noexcept;

}  // namespace qs
