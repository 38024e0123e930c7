#pragma once
/// \file PreprocessCommon.h
/// Types and helpers shared by the pre-processing steps (LineWeights, LineSmoothing,
/// LineResampling) and the ScanlinePreprocessor that chains them. Internal to core/preprocess (ScanlinePreprocess.cpp and its step files); not a public API.

#include "core/common/Error.h"

#include <Eigen/Geometry>

#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>
#include <utility>
#include <vector>

// The window loops get an AVX2 clone next to the baseline SSE2 one (chosen at load time by the
// CPU), as the build targets plain x86-64.
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__)
#define QS_SIMD_CLONES __attribute__((noinline, target_clones("avx2", "default")))
#else
#define QS_SIMD_CLONES
#endif

#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__)
#define QS_HAVE_FMA_PATH 1
#endif

namespace qs::pre {

#ifdef QS_HAVE_FMA_PATH
/// Whether the CPU has AVX2 and FMA (checked once): the kernels written for them with
/// target("avx2,fma") are chosen at run time (target_clones dispatches on one feature only).
/// Tests only: set to false, haveAvx2Fma() reports false, so that the plain kernels run (what a
/// CPU without FMA executes). Not thread-safe; set it before processing.
inline bool& fmaKernelsAllowed() {
    static bool allowed = true;
    return allowed;
}
inline bool haveAvx2Fma() {
    static const bool ok = [] {
        __builtin_cpu_init();
        return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
    }();
    return ok && fmaKernelsAllowed();
}
#endif

/// The k-th smallest (k < n) of the n values whose bits are u[0..n), all of them non-negative
/// doubles or +inf (their bits then order as the values do; no NaN, no -0): the same value as
/// std::nth_element puts at k. u is overwritten. The spacing median of the outlier step
/// (ScanlinePreprocess.cpp).
std::uint64_t kthBits(std::uint64_t* u, std::size_t n, std::size_t k);

using Vec3 = Eigen::Vector3d;
using Run = std::pair<std::size_t, std::size_t>;  // [begin, end) in the compacted points

constexpr double kPi = 3.14159265358979323846;
constexpr double kInf = std::numeric_limits<double>::infinity();

inline void require(bool ok, const std::string& what) {
    if (!ok) throw InvalidArgument("preprocess: " + what);
}

}  // namespace qs::pre
