#include "core/session/ScanPlan.h"

#include "core/common/Format.h"

#include "core/common/Error.h"
#include "core/common/Json.h"
#include "core/common/JsonFields.h"

#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

namespace qs {

namespace {

std::string num(double v) { return formatNumber(v, 6); }

constexpr int kMaxCaptures = 10'000'000;

}  // namespace

const char* sweepModeName(SweepMode mode) noexcept {
    return mode == SweepMode::StepAndShoot ? "step_and_shoot" : "continuous";
}

int PassPlan::captureCount() const {
    const double spacing = mode == SweepMode::StepAndShoot ? stepMm : captureSpacingMm;
    if (!(spacing > 0.0)) return 0;
    // The small epsilon keeps "0 to 120 at 0.2" at 601 positions despite rounding.
    const double n = std::floor(std::fabs(endMm - startMm) / spacing + 1e-9) + 1.0;
    return n > double(kMaxCaptures) ? kMaxCaptures + 1 : int(n);
}

double PassPlan::capturePositionMm(int i) const {
    const double spacing = mode == SweepMode::StepAndShoot ? stepMm : captureSpacingMm;
    return startMm + (endMm >= startMm ? 1.0 : -1.0) * spacing * double(i);
}

ScanPlan generateScanPlan(const PlanGeneratorParams& p) {
    if (p.rotations < 1)
        throw InvalidArgument("generateScanPlan: rotations must be >= 1, got " + std::to_string(p.rotations));
    ScanPlan plan;
    std::ostringstream name;
    name << p.rotations << " rotations of " << p.rotationStepDeg << " deg, sweep " << p.sweepAxis << ' '
         << p.startMm << " to " << p.endMm << " mm at " << p.stepMm << " mm";
    plan.name = name.str();
    for (int i = 0; i < p.rotations; ++i) {
        PassPlan pass;
        pass.rotationDeg = p.firstRotationDeg + p.rotationStepDeg * i;
        pass.name = "rot" + num(pass.rotationDeg);
        pass.sweepAxis = p.sweepAxis;
        pass.startMm = p.startMm;
        pass.endMm = p.endMm;
        pass.mode = p.mode;
        pass.stepMm = p.stepMm;
        pass.captureSpacingMm = p.stepMm;
        pass.velocityMmS = p.velocityMmS;
        pass.sensors = p.sensors;
        pass.mesher = p.mesher;
        plan.passes.push_back(pass);
    }
    validateScanPlan(plan);
    return plan;
}

void validateScanPlan(const ScanPlan& plan) {
    if (plan.passes.empty()) throw InvalidArgument("scan plan '" + plan.name + "': passes: the plan has no pass");
    for (std::size_t k = 0; k < plan.passes.size(); ++k) {
        const PassPlan& p = plan.passes[k];
        const std::string at = "passes[" + std::to_string(k) + "]";
        auto bad = [&](const std::string& field, const std::string& why) {
            throw InvalidArgument("scan plan '" + plan.name + "': " + at + "." + field + ": " + why);
        };
        auto finite = [&](const std::string& field, double v) {
            if (!std::isfinite(v)) bad(field, "must be a finite number, got " + num(v));
        };
        finite("rotation_deg", p.rotationDeg);
        finite("start_mm", p.startMm);
        finite("end_mm", p.endMm);
        if (p.sweepAxis.empty()) bad("sweep_axis", "must name an axis");
        if (p.mode == SweepMode::StepAndShoot) {
            if (!(p.stepMm > 0.0) || !std::isfinite(p.stepMm)) bad("step_mm", "must be > 0, got " + num(p.stepMm));
        } else {
            if (!(p.velocityMmS > 0.0) || !std::isfinite(p.velocityMmS))
                bad("velocity_mm_s", "must be > 0, got " + num(p.velocityMmS));
            if (!(p.captureSpacingMm > 0.0) || !std::isfinite(p.captureSpacingMm))
                bad("capture_spacing_mm", "must be > 0, got " + num(p.captureSpacingMm));
        }
        if (p.captureCount() > kMaxCaptures)
            bad("step_mm", "gives " + std::to_string(p.captureCount()) + " captures, more than " +
                               std::to_string(kMaxCaptures));
        for (const auto& [axis, pos] : p.fixedAxesMm) {
            if (axis == p.sweepAxis) bad("fixed_axes." + axis, "is the sweep axis");
            finite("fixed_axes." + axis, pos);
        }
        if (p.sensors.empty()) bad("sensors", "must name at least one sensor");
        std::set<int> seen;
        for (int s : p.sensors) {
            if (s < 0) bad("sensors", "sensor indices are >= 0, got " + std::to_string(s));
            if (!seen.insert(s).second) bad("sensors", "sensor " + std::to_string(s) + " is listed twice");
        }
        if (!(p.laser.powerPercent > 0.0 && p.laser.powerPercent <= 100.0))
            bad("laser.power_percent", "must be in (0, 100], got " + num(p.laser.powerPercent));
        if (!(p.laser.exposureMs > 0.0) || !std::isfinite(p.laser.exposureMs))
            bad("laser.exposure_ms", "must be > 0, got " + num(p.laser.exposureMs));
        if (p.mesher.cols < 0 || p.mesher.cols > 100000)
            bad("mesher.cols", "must be in [0, 100000] (0 = sensor default), got " + std::to_string(p.mesher.cols));
        if (!(p.mesher.maxGapFactor > 1.0) || !std::isfinite(p.mesher.maxGapFactor))
            bad("mesher.max_gap_factor", "must be > 1, got " + num(p.mesher.maxGapFactor));
        if (p.mesher.fillGapsKnots < 0)
            bad("mesher.fill_gaps", "must be >= 0, got " + std::to_string(p.mesher.fillGapsKnots));
        try {
            validatePreprocessParams(p.preprocess);
        } catch (const InvalidArgument& e) {
            bad("preprocess", e.what());
        }
    }
}

Json scanPlanToJson(const ScanPlan& plan) {
    Json root = Json::object();
    root.set("format", "quadscan scan plan");
    root.set("version", ScanPlan::kVersion);
    root.set("name", plan.name);
    Json passes = Json::array();
    for (const PassPlan& p : plan.passes) {
        Json j = Json::object();
        j.set("name", p.name);
        j.set("rotation_deg", p.rotationDeg);
        j.set("sweep_axis", p.sweepAxis);
        j.set("start_mm", p.startMm);
        j.set("end_mm", p.endMm);
        j.set("mode", sweepModeName(p.mode));
        if (p.mode == SweepMode::StepAndShoot) {
            j.set("step_mm", p.stepMm);
        } else {
            j.set("velocity_mm_s", p.velocityMmS);
            j.set("capture_spacing_mm", p.captureSpacingMm);
        }
        Json fixed = Json::object();
        for (const auto& [axis, pos] : p.fixedAxesMm) fixed.set(axis, pos);
        j.set("fixed_axes", fixed);
        Json sensors = Json::array();
        for (int s : p.sensors) sensors.push(s);
        j.set("sensors", sensors);
        j.set("laser", Json::Object{{"enabled", Json(p.laser.enabled)},
                                    {"power_percent", Json(p.laser.powerPercent)},
                                    {"exposure_ms", Json(p.laser.exposureMs)}});
        j.set("mesher", Json::Object{{"cols", Json(p.mesher.cols)},
                                     {"max_gap_factor", Json(p.mesher.maxGapFactor)},
                                     {"fill_gaps", Json(p.mesher.fillGapsKnots)}});
        if (anyPreprocessStep(p.preprocess)) {  // plans without pre-processing keep their JSON
            const PreprocessParams& q = p.preprocess;
            j.set("preprocess", Json::Object{{"weights", Json(q.weights.enabled)},
                                             {"outliers", Json(q.outliers.enabled)},
                                             {"smooth", Json(q.smoothing.enabled)},
                                             {"smooth_tolerance_mm", Json(q.smoothing.toleranceMm)},
                                             {"resample", Json(q.resample.enabled)},
                                             {"resample_spacing_mm", Json(q.resample.spacing)},
                                             {"max_deviation_mm", Json(q.resample.maxDeviationMm)}});
        }
        passes.push(j);
    }
    root.set("passes", passes);
    return root;
}

ScanPlan scanPlanFromJson(const Json& json, const std::string& source) {
    JsonFields root(json, source, "");
    const std::string format = root.string("format", "quadscan scan plan");
    if (format != "quadscan scan plan") root.fail("format", "expected \"quadscan scan plan\", got \"" + format + "\"");
    const int version = int(root.integer("version", ScanPlan::kVersion, -1000000, 1000000));
    if (version != ScanPlan::kVersion)
        root.fail("version", "unsupported plan version " + std::to_string(version) + " (this build reads version " +
                                 std::to_string(ScanPlan::kVersion) + ")");
    ScanPlan plan;
    plan.name = root.string("name", plan.name);
    const Json* passes = root.get("passes");
    if (!passes) root.fail("passes", "missing: a plan needs a list of passes");
    if (!passes->isArray()) root.fail("passes", std::string("expected an array, got ") + Json::typeName(passes->type()));
    root.rejectUnknown();
    for (std::size_t k = 0; k < passes->size(); ++k) {
        const std::string at = "passes[" + std::to_string(k) + "]";
        JsonFields r((*passes)[k], source, at);
        PassPlan p;
        p.name = r.string("name", "pass" + std::to_string(k));
        p.rotationDeg = r.number("rotation_deg", p.rotationDeg);
        p.sweepAxis = r.string("sweep_axis", p.sweepAxis);
        p.startMm = r.number("start_mm", p.startMm);
        p.endMm = r.number("end_mm", p.endMm);
        const std::string mode = r.string("mode", sweepModeName(p.mode));
        if (mode == "step_and_shoot") p.mode = SweepMode::StepAndShoot;
        else if (mode == "continuous") p.mode = SweepMode::Continuous;
        else r.fail("mode", "expected \"step_and_shoot\" or \"continuous\", got \"" + mode + "\"");
        p.stepMm = r.number("step_mm", p.stepMm);
        p.velocityMmS = r.number("velocity_mm_s", p.velocityMmS);
        p.captureSpacingMm = r.number("capture_spacing_mm", p.mode == SweepMode::Continuous ? p.stepMm : p.captureSpacingMm);
        if (const Json* fixed = r.get("fixed_axes")) {
            if (!fixed->isObject()) r.fail("fixed_axes", "expected an object of axis: position");
            for (const auto& [axis, v] : fixed->asObject()) {
                if (!v.isNumber()) r.fail("fixed_axes." + axis, "expected a number, got " + v.dump());
                p.fixedAxesMm[axis] = v.asNumber();
            }
        }
        if (const Json* sensors = r.get("sensors")) {
            if (!sensors->isArray()) r.fail("sensors", "expected an array of sensor indices");
            p.sensors.clear();
            for (std::size_t i = 0; i < sensors->size(); ++i) {
                const Json& s = (*sensors)[i];
                if (!s.isNumber() || std::floor(s.asNumber()) != s.asNumber() || std::fabs(s.asNumber()) > 1e6)
                    r.fail("sensors[" + std::to_string(i) + "]", "expected a sensor index, got " + s.dump());
                p.sensors.push_back(int(s.asNumber()));
            }
        }
        if (const Json* laser = r.get("laser")) {
            JsonFields l(*laser, source, r.child("laser"));
            p.laser.enabled = l.boolean("enabled", p.laser.enabled);
            p.laser.powerPercent = l.number("power_percent", p.laser.powerPercent);
            p.laser.exposureMs = l.number("exposure_ms", p.laser.exposureMs);
            l.rejectUnknown();
        }
        if (const Json* mesher = r.get("mesher")) {
            JsonFields m(*mesher, source, r.child("mesher"));
            p.mesher.cols = int(m.integer("cols", p.mesher.cols, -2000000000, 2000000000));
            p.mesher.maxGapFactor = m.number("max_gap_factor", p.mesher.maxGapFactor);
            p.mesher.fillGapsKnots = int(m.integer("fill_gaps", p.mesher.fillGapsKnots, -2000000000, 2000000000));
            m.rejectUnknown();
        }
        if (const Json* pre = r.get("preprocess")) {
            // The steps of `quadscan-cli mesh --preprocess`, checked here with their JSON keys.
            JsonFields q(*pre, source, r.child("preprocess"));
            PreprocessParams& pp = p.preprocess;
            pp.weights.enabled = q.boolean("weights", false);
            pp.outliers.enabled = q.boolean("outliers", false);
            pp.smoothing.enabled = q.boolean("smooth", false);
            pp.smoothing.toleranceMm = q.number("smooth_tolerance_mm", pp.smoothing.toleranceMm);
            if (!(pp.smoothing.toleranceMm > 0.0) || !std::isfinite(pp.smoothing.toleranceMm))
                q.fail("smooth_tolerance_mm", "must be a distance in mm > 0, got " + num(pp.smoothing.toleranceMm));
            pp.resample.enabled = q.boolean("resample", false);
            pp.resample.spacing = q.number("resample_spacing_mm", pp.resample.spacing);
            if (!(pp.resample.spacing >= 0.0) || !std::isfinite(pp.resample.spacing))
                q.fail("resample_spacing_mm", "must be >= 0 (0 = keep the point count), got " + num(pp.resample.spacing));
            pp.resample.maxDeviationMm = q.number("max_deviation_mm", pp.resample.maxDeviationMm);
            if (!(pp.resample.maxDeviationMm > 0.0) || !std::isfinite(pp.resample.maxDeviationMm))
                q.fail("max_deviation_mm", "must be a distance in mm > 0, got " + num(pp.resample.maxDeviationMm));
            q.rejectUnknown();
        }
        r.rejectUnknown();
        plan.passes.push_back(p);
    }
    try {
        validateScanPlan(plan);
    } catch (const InvalidArgument& e) {
        throw FormatError(source, "", e.what());
    }
    return plan;
}

ScanPlan loadScanPlan(const std::string& path) { return scanPlanFromJson(Json::parseFile(path), path); }

void saveScanPlan(const std::string& path, const ScanPlan& plan) {
    validateScanPlan(plan);
    std::ofstream f(path, std::ios::binary | std::ios::trunc);
    if (!f) throw FormatError(path, "", "cannot open file for writing");
    f << scanPlanToJson(plan).dump(2) << '\n';
    if (!f) throw FormatError(path, "", "write failed (disk full?)");
}

}  // namespace qs
