#pragma once
/// \file PreprocessSimd.h
/// AVX2 helpers shared by the pre-processing kernels written for target("avx2,fma") (chosen at
/// run time by haveAvx2Fma(), PreprocessCommon.h). Internal to core/preprocess.

#include "core/preprocess/PreprocessCommon.h"

#ifdef QS_HAVE_FMA_PATH
#include <immintrin.h>

#include <cmath>
#include <cstddef>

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

/// For the n segments of the packed xyz points: out[i] = (dx^2 + dy^2) + dz^2 of p[i+1] - p[i]
/// (Root = false), or its IEEE square root (Root = true: the operations of Eigen's norm() on a
/// Vector3d, so the same values). 4 segments at a time, the points transposed once (the next
/// block's first point shifted in), not loaded twice; the tail in scalar code with the same
/// operations.
template <bool Root>
__attribute__((noinline, target("avx2,fma"))) void segmentLengthsAvx2(std::size_t n, const double* xyz, double* out) {
    std::size_t i = 0;
    if (n >= 8) {
        __m256d x, y, z;
        loadXyz4(xyz, x, y, z);
        for (; i + 8 <= n + 1; i += 4) {  // points i .. i + 7 exist
            __m256d nx, ny, nz;
            loadXyz4(xyz + 3 * (i + 4), nx, ny, nz);
            const __m256d dx = _mm256_sub_pd(shiftIn(x, nx), x), dy = _mm256_sub_pd(shiftIn(y, ny), y),
                          dz = _mm256_sub_pd(shiftIn(z, nz), z);
            const __m256d sq = _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(dx, dx), _mm256_mul_pd(dy, dy)), _mm256_mul_pd(dz, dz));
            _mm256_storeu_pd(out + i, Root ? _mm256_sqrt_pd(sq) : sq);
            x = nx;
            y = ny;
            z = nz;
        }
    }
    for (; i < n; ++i) {
        const double dx = xyz[3 * i + 3] - xyz[3 * i], dy = xyz[3 * i + 4] - xyz[3 * i + 1],
                     dz = xyz[3 * i + 5] - xyz[3 * i + 2];
        const double sq = (dx * dx + dy * dy) + dz * dz;
        out[i] = Root ? std::sqrt(sq) : sq;
    }
}

}  // namespace qs::pre
#endif
