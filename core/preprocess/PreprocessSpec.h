#pragma once
/// \file PreprocessSpec.h
/// The short text form of the pre-processing settings that the CLI accepts
/// (`--preprocess weights,outliers,smooth=0.05,resample=0.2,dev=0.02`), shared by every command
/// and by the scan plan's documentation so the steps are named the same everywhere.

#include "core/preprocess/ScanlinePreprocess.h"

#include <string>

namespace qs {

/// Parses "STEP[,STEP...]" with the steps `weights`, `outliers`, `smooth[=TOL_MM]`,
/// `resample[=SPACING_MM]` (no value: keep each run's point count) and `dev=MM` (the resampling
/// deviation); `none` (alone) or "" = no step. Unmentioned parameters keep their defaults.
/// Throws qs::InvalidArgument naming the token and the reason ("preprocess spec: bad value
/// '-1' for smooth (a number > 0)").
PreprocessParams parsePreprocessSpec(const std::string& spec);

/// The spec that parsePreprocessSpec turns back into the same enabled steps and values
/// ("none" when no step is enabled).
std::string preprocessSpecString(const PreprocessParams& params);

}  // namespace qs
