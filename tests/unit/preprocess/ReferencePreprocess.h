#pragma once
/// \file ReferencePreprocess.h
/// The scanline pre-processing chain as it was before the round-3 optimisations (commit 6849aee),
/// kept as the reference the optimised core/preprocess is compared against, bit for bit.

#include "core/preprocess/ScanlinePreprocess.h"

namespace qs::ref {

/// ScanlinePreprocessor::process (organized = false) / processOrganized (true) of the reference
/// code. Params must be valid (validatePreprocessParams).
PreprocessResult referencePreprocess(const Scanline& line, const PreprocessParams& params, const Scanline* prev,
                                     const Scanline* next, bool organized);

}  // namespace qs::ref
