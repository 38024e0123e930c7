#include "core/common/Error.h"
#include "core/common/Json.h"
#include "core/session/ScanPlan.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <string>

using namespace qs;

namespace {
std::string errorOf(const std::string& text) {
    try {
        scanPlanFromJson(Json::parse(text), "plan.json");
    } catch (const Error& e) {
        return e.what();
    }
    return "";
}
}  // namespace

TEST(ScanPlan, GeneratesEightRotationsSweepingAt0_2mm) {
    PlanGeneratorParams g;  // 8 x 45 deg, 0..120 mm at 0.2 mm
    ScanPlan plan = generateScanPlan(g);
    ASSERT_EQ(plan.passes.size(), 8u);
    EXPECT_DOUBLE_EQ(plan.passes[7].rotationDeg, 315.0);
    EXPECT_EQ(plan.passes[0].captureCount(), 601);
    EXPECT_NEAR(plan.passes[0].capturePositionMm(600), 120.0, 1e-9);
}

TEST(ScanPlan, BackwardSweepCountsAndPositions) {
    PassPlan p;
    p.startMm = 10;
    p.endMm = 0;
    p.stepMm = 2.5;
    EXPECT_EQ(p.captureCount(), 5);
    EXPECT_DOUBLE_EQ(p.capturePositionMm(4), 0.0);
}

TEST(ScanPlan, JsonRoundTripKeepsEveryField) {
    PlanGeneratorParams g;
    g.rotations = 2;
    g.sensors = {0, 1};
    g.mesher.cols = 1024;
    ScanPlan plan = generateScanPlan(g);
    plan.passes[1].mode = SweepMode::Continuous;
    plan.passes[1].velocityMmS = 20;
    plan.passes[1].captureSpacingMm = 0.25;
    plan.passes[1].fixedAxesMm["Y"] = 5.0;
    plan.passes[1].laser.powerPercent = 40;
    const std::string path = testing::TempDir() + "/plan_roundtrip.json";
    saveScanPlan(path, plan);
    ScanPlan back = loadScanPlan(path);
    EXPECT_EQ(scanPlanToJson(back), scanPlanToJson(plan));
    EXPECT_EQ(back.passes[1].mode, SweepMode::Continuous);
    EXPECT_DOUBLE_EQ(back.passes[1].fixedAxesMm.at("Y"), 5.0);
    std::remove(path.c_str());
}

TEST(ScanPlan, BadPlansNameFileFieldAndValue) {
    EXPECT_EQ(errorOf(R"({"passes":[]})"), "plan.json: scan plan 'plan': passes: the plan has no pass");
    EXPECT_EQ(errorOf(R"({"passes":[{"step_mm":-1}]})"),
              "plan.json: scan plan 'plan': passes[0].step_mm: must be > 0, got -1");
    EXPECT_EQ(errorOf(R"({"passes":[{"step_m":1}]})"), "plan.json: passes[0].step_m: unknown key");
    EXPECT_EQ(errorOf(R"({"passes":[{"mode":"fast"}]})"),
              "plan.json: passes[0].mode: expected \"step_and_shoot\" or \"continuous\", got \"fast\"");
    EXPECT_EQ(errorOf(R"({"passes":[{"sensors":[0,0]}]})"),
              "plan.json: scan plan 'plan': passes[0].sensors: sensor 0 is listed twice");
    EXPECT_EQ(errorOf(R"({"version":7,"passes":[{}]})"),
              "plan.json: version: unsupported plan version 7 (this build reads version 1)");
    EXPECT_EQ(errorOf(R"({"passes":[{"mesher":{"max_gap_factor":0.5}}]})"),
              "plan.json: scan plan 'plan': passes[0].mesher.max_gap_factor: must be > 1, got 0.5");
    EXPECT_EQ(errorOf(R"({"passes":[{"start_mm":"zero"}]})"),
              "plan.json: passes[0].start_mm: expected a number, got a string");
    EXPECT_NE(errorOf(R"({"passes":[{"step_mm":1e-9}]})").find("captures, more than"), std::string::npos);
    EXPECT_THROW(loadScanPlan("/nonexistent/plan.json"), FormatError);
}

TEST(ScanPlan, PreprocessSettingsRoundTripPerPass) {
    PlanGeneratorParams g;
    g.rotations = 2;
    ScanPlan plan = generateScanPlan(g);
    PreprocessParams& pp = plan.passes[1].preprocess;
    pp.weights.enabled = pp.outliers.enabled = pp.smoothing.enabled = pp.resample.enabled = true;
    pp.smoothing.toleranceMm = 0.08;
    pp.resample.spacing = 0.25;
    pp.resample.maxDeviationMm = 0.03;
    const std::string path = testing::TempDir() + "/plan_preprocess.json";
    saveScanPlan(path, plan);
    const ScanPlan back = loadScanPlan(path);
    EXPECT_EQ(scanPlanToJson(back), scanPlanToJson(plan));
    EXPECT_FALSE(anyPreprocessStep(back.passes[0].preprocess));  // pass 0 has none (and no JSON key)
    EXPECT_EQ(scanPlanToJson(back).at("passes")[0].find("preprocess"), nullptr);
    const PreprocessParams& q = back.passes[1].preprocess;
    EXPECT_TRUE(q.weights.enabled && q.outliers.enabled && q.smoothing.enabled && q.resample.enabled);
    EXPECT_DOUBLE_EQ(q.smoothing.toleranceMm, 0.08);
    EXPECT_DOUBLE_EQ(q.resample.spacing, 0.25);
    EXPECT_DOUBLE_EQ(q.resample.maxDeviationMm, 0.03);
    std::remove(path.c_str());
}

TEST(ScanPlan, BadPreprocessValuesNameFileKeyAndReason) {
    EXPECT_EQ(errorOf(R"({"passes":[{"preprocess":{"smooth":true,"smooth_tolerance_mm":-1}}]})"),
              "plan.json: passes[0].preprocess.smooth_tolerance_mm: must be a distance in mm > 0, got -1");
    EXPECT_EQ(errorOf(R"({"passes":[{},{"preprocess":{"max_deviation_mm":0}}]})"),
              "plan.json: passes[1].preprocess.max_deviation_mm: must be a distance in mm > 0, got 0");
    EXPECT_EQ(errorOf(R"({"passes":[{"preprocess":{"resample_spacing_mm":-0.5}}]})"),
              "plan.json: passes[0].preprocess.resample_spacing_mm: must be >= 0 (0 = keep the point count), got -0.5");
    EXPECT_EQ(errorOf(R"({"passes":[{"preprocess":{"weights":"yes"}}]})"),
              "plan.json: passes[0].preprocess.weights: expected true or false, got \"yes\"");
    EXPECT_EQ(errorOf(R"({"passes":[{"preprocess":{"smoothing":true}}]})"),
              "plan.json: passes[0].preprocess.smoothing: unknown key");
    EXPECT_EQ(errorOf(R"({"passes":[{"preprocess":[1]}]})"),
              "plan.json: passes[0].preprocess: expected an object, got an array");
    // A plan built in code is checked by validateScanPlan with the core parameter names.
    PlanGeneratorParams g;
    g.rotations = 1;
    ScanPlan plan = generateScanPlan(g);
    plan.passes[0].preprocess.smoothing.radiusPoints = 0;
    try {
        validateScanPlan(plan);
        ADD_FAILURE() << "no error";
    } catch (const InvalidArgument& e) {
        EXPECT_NE(std::string(e.what()).find("passes[0].preprocess: preprocess: smoothing needs radiusPoints >= 1"),
                  std::string::npos)
            << e.what();
    }
}
