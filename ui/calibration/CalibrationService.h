#pragma once
/// \file CalibrationService.h
/// What the calibration wizard needs from the app, in core/standard types only (the wizard
/// never sees OpenCV or hardware classes): run one step with its inputs and report quality
/// figures judged against documented thresholds, and save the accumulated calibration. The
/// app implements it over hardware/laser/CalibrationProcedure (app/gui/CalibrationWiring).
/// `run` is called on a worker thread, one step at a time.

#include "core/common/ProgressSink.h"

#include <functional>
#include <string>
#include <vector>

namespace qs::ui {

enum class CalibrationStepKind { CameraIntrinsics = 0, LaserPlane = 1, StageRotaryAxis = 2, StageLinearAxes = 3 };

/// One quality figure and its verdict.
struct CalibrationFigureCheck {
    std::string name;   ///< "reprojection rms"
    double value = 0.0;
    std::string unit;   ///< "px", "mm", "deg"
    /// The rule it is judged by ("< 0.5 px"); empty when the figure is informational.
    std::string rule;
    bool pass = true;   ///< meaningful when `rule` is set
};

struct CalibrationStepOutcome {
    /// The step ran and produced a result (false: board not found, degenerate input...).
    bool ok = false;
    /// What happened or why it failed (names frames / values).
    std::string message;
    std::vector<CalibrationFigureCheck> figures;

    /// ok and every judged figure within its threshold.
    bool passed() const {
        if (!ok) return false;
        for (const auto& f : figures)
            if (!f.rule.empty() && !f.pass) return false;
        return true;
    }
};

/// Inputs of the steps. Image paths are files the app can read (PNG, JPEG).
struct CalibrationInputs {
    std::vector<std::string> boardImages;     ///< camera step: chessboard views
    std::vector<std::string> laserOnImages;   ///< laser step: board with the laser on, one per pose
    std::vector<std::string> laserOffImages;  ///< ... and the same pose with the laser off
    /// Laser step: where to look for the stripe, px (width or height 0 = whole image).
    int roiX = 0, roiY = 0, roiWidth = 0, roiHeight = 0;
    /// Laser step: the stripe runs roughly vertically (one point per image row).
    bool stripePerRow = false;
};

/// Images captured from the devices' camera for a step, written to files the step reads.
struct CalibrationCaptureOutcome {
    bool ok = false;
    /// What was captured, or why not (no camera, not streaming...).
    std::string message;
    /// The captured files (camera step: boardImages; laser step: laserOn/OffImages, ROI and
    /// stripe direction for them).
    CalibrationInputs inputs;
    /// true: the capture is a complete set that replaces the page's lists (the simulator
    /// renders all views at once); false: add to them (a live camera gives one pose per click).
    bool replace = false;
};

struct CalibrationService {
    /// Runs a step (worker thread). Throws nothing for bad input: failures are outcomes.
    std::function<CalibrationStepOutcome(CalibrationStepKind, const CalibrationInputs&, ProgressSink*)> run;
    /// Title and operator instructions of a step.
    std::function<std::string(CalibrationStepKind)> title;
    std::function<std::string(CalibrationStepKind)> instructions;
    /// Writes the calibration file (JSON). Throws qs::Error naming the file on failure.
    std::function<void(const std::string& path)> save;
    /// Captures images for a step from the connected camera (worker thread; failures are
    /// outcomes). Unset: the pages show no capture button.
    std::function<CalibrationCaptureOutcome(CalibrationStepKind, ProgressSink*)> capture;
    /// Capture button text of a step ("Capture from the simulated camera"); "" = no button for
    /// that step. Unset: no buttons.
    std::function<std::string(CalibrationStepKind)> captureLabel;
    /// Inputs to start with (e.g. the sample calibration images); may be empty.
    CalibrationInputs defaults;
};

}  // namespace qs::ui
