#pragma once
/// \file ReferencePreprocess.h
/// The scanline pre-processing chain as it was before the round-3 optimisations (commit 6849aee),
/// kept as the reference the optimised core/preprocess is compared against, bit for bit
/// (PreprocessReferenceTest), and as the "before" of the same-process A/B in bench_preprocess.

#include "core/preprocess/ScanlinePreprocess.h"

#include <memory>

namespace qs::ref {

/// ScanlinePreprocessor of commit 6849aee: process(..., false) = process, (..., true) =
/// processOrganized. Params must be valid (validatePreprocessParams); buffers are reused.
class ReferencePreprocessor {
public:
    explicit ReferencePreprocessor(const PreprocessParams& params);
    ~ReferencePreprocessor();
    ReferencePreprocessor(const ReferencePreprocessor&) = delete;
    ReferencePreprocessor& operator=(const ReferencePreprocessor&) = delete;
    const PreprocessResult& process(const Scanline& line, const Scanline* prev, const Scanline* next, bool organized);

private:
    struct Workspace;
    PreprocessParams m_params;
    std::unique_ptr<Workspace> m_ws;
    PreprocessResult m_result;
};

/// One line through a fresh ReferencePreprocessor.
PreprocessResult referencePreprocess(const Scanline& line, const PreprocessParams& params, const Scanline* prev,
                                     const Scanline* next, bool organized);

}  // namespace qs::ref
