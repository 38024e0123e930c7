#pragma once
/// \file PreprocessSimd.h
/// AVX2 helpers shared by the pre-processing kernels written for target("avx2,fma") (chosen at
/// run time by haveAvx2Fma(), PreprocessCommon.h). Internal to core/preprocess.

#include "core/preprocess/PreprocessCommon.h"

#ifdef QS_HAVE_FMA_PATH
#include <immintrin.h>

namespace qs::pre {

/// x, y, z of 4 packed xyz points (12 doubles) into one vector each.
__attribute__((always_inline, target("avx2,fma"))) inline void loadXyz4(const double* q, __m256d& x, __m256d& y,
                                                                         __m256d& z) {
    const __m256d l0 = _mm256_loadu_pd(q), l1 = _mm256_loadu_pd(q + 4), l2 = _mm256_loadu_pd(q + 8);
    const __m256d a = _mm256_permute2f128_pd(l0, l1, 0x30);  // x0 y0 | x2 y2
    const __m256d b = _mm256_permute2f128_pd(l1, l2, 0x30);  // y1 z1 | y3 z3
    const __m256d c = _mm256_permute2f128_pd(l0, l2, 0x21);  // z0 x1 | z2 x3
    x = _mm256_blend_pd(a, c, 0xA);
    y = _mm256_shuffle_pd(a, b, 0x5);
    z = _mm256_blend_pd(c, b, 0xA);
}

/// (v1, v2, v3, w0) from v = (v0 .. v3) and the next block w.
__attribute__((always_inline, target("avx2,fma"))) inline __m256d shiftIn(__m256d v, __m256d w) {
    return _mm256_permute4x64_pd(_mm256_blend_pd(v, w, 0x1), 0x39);
}

}  // namespace qs::pre
#endif
