#pragma once
/// \file ProjectionKernels.h
/// The per-point and per-column loops of QuadMesher's grid projection (see QuadMesher.h for the
/// rules), each in a plain scalar version (the x86-64 baseline) and, on x86-64 with GCC or
/// clang, an AVX2 version chosen at run time when the CPU has AVX2. Both versions do the same
/// IEEE double operations in the same order (no FMA contraction: the AVX2 code is compiled
/// for target "avx2" only), so they give the same bits, and MesherEquivalence compares both
/// with the reference walk. Internal to core/mesh (QuadMesher.cpp and its tests).
///
/// Knot arithmetic: emitColumnKnots computes s in double and the position p0 + s (p1 - p0) in
/// float (s rounded to float once), where the general walk and the reference lerp in double and
/// round once. With u = 2^-24 and M = the largest |coordinate| of the two end points, the float
/// lerp is within 3 u |p1 - p0| + u |p| of the exact point and the double one within u |p|, so the
/// two differ by at most 8 u M = 4 FLT_EPSILON M per coordinate (1.2e-4 mm at 250 mm, 4.8e-4 mm
/// at 1 m; M is the float position's own ulp scale, so this is a few ulps): far below the chord
/// sagitta the analytic tests bound (docs/mesher.md, "Interpolation error bound"; 1 mm chords
/// on a 100 mm sphere sag 1.25e-3 mm). MesherEquivalence checks the fast path's knots against that bound;
/// streaming and batch run the same kernels and stay equal bit for bit.

#include <Eigen/Core>

#include <cstddef>
#include <cstdint>

namespace qs::projection {

/// Tests only: false makes haveAvx2() report false, so that the scalar kernels run (what a CPU
/// without AVX2 executes). Not thread-safe; set it before constructing a QuadMesher.
bool& simdKernelsAllowed() noexcept;
/// Whether the AVX2 kernels are used (the CPU has AVX2 and simdKernelsAllowed()).
bool haveAvx2() noexcept;

/// Laser geometry of one line: origin o, unit fan direction d, unit u = n x d.
struct PlaneFrame {
    double ox, oy, oz;
    double dx, dy, dz;
    double ux, uy, uz;
};

/// Pass 1 over the n points: plane coordinates A[i] = (p - o) . d, B[i] = (p - o) . u, with
/// A = -1, B = 0 for unusable points (NaN, or a <= 0: behind the laser), and the squared
/// segment lengths L[i] = |p_i - p_{i-1}|^2 (difference in float, squares summed in double;
/// L[0] = 0). Returns the number of unusable points. A, B and L hold n values.
std::size_t planeCoordinates(const Eigen::Vector3f* pts, std::size_t n, const PlaneFrame& f, double* A, double* B,
                             double* L, bool avx2);

/// Direction of a line whose theta is strictly monotonic over all its n >= 2 points: +1 when
/// every cross product A[i-1] B[i] - B[i-1] A[i] is > 0, -1 when every one is < 0, else 0.
int strictMonotonicDirection(const double* A, const double* B, std::size_t n, bool avx2);

/// Output row of emitColumnKnots (positions, weights, validity of one grid row).
struct KnotRow {
    Eigen::Vector3f* pos;
    float* wgt;
    std::uint8_t* val;
};

/// Phase B of the single-run fast path: for each column k in [kLo, kHi], seg[k] is the end point
/// index i > 0 of the segment i-1 -> i owning the column, or 0 (not bridged). Writes the knot
/// (exact ray/segment intersection, s = f0 / (f0 - f1) clamped to [0, 1]; weight 1 or the
/// interpolated quality) with valid = 1, or position 0, weight 0, valid 0 for seg[k] = 0.
void emitColumnKnots(const Eigen::Vector3f* pts, const float* quality, const double* A, const double* B,
                     const double* tk, const std::int32_t* seg, int kLo, int kHi, const KnotRow& out, bool avx2);

/// The column tables of a single-run walk: tk[c] = tan(theta_c); lo[c] = tk[c] - tol for c < cols and
/// lo[cols] = +inf; hi[c] = tk[c] + tol for c < cols and hi[-1] = -inf (tol: the run's end
/// tolerance in tan theta, see QuadMesher.h), so that the walk needs no bounds test.
struct ColumnTables {
    const double* tk;
    const double* lo;
    const double* hi;
    int cols;
};

/// The single-run fast path (phases A and B of QuadMesher::projectSingleRun): a line of n >= 2
/// usable points whose theta should be strictly monotonic in direction dir (+1 / -1; the sign of
/// the first cross product). Returns false, with the row's knots partly written, when it is not
/// (strictMonotonicDirection(A, B, n) != dir; tested on the way by the AVX2 version): the caller
/// then redoes the row. Otherwise walks the
/// columns from kStart (the first column of the run: increasing theta, lower_bound of
/// t0 - tol; decreasing, upper_bound of t0 + tol minus 1) along the line: the segment
/// i-1 -> i owns the columns c with a_i lo[c] <= b_i (decreasing: a_i hi[c] >= b_i) that the
/// previous segments left, and is bridged when L[i] <= maxGap2. Writes the knot of every visited
/// column (as emitColumnKnots, seg as scratch of cols entries) and returns the visited columns
/// [kLo, kHi] (kHi < kLo when none).
/// The AVX2 version tests 4 points at a time for the common case of one column per point (points
/// on the column rays: a sensor whose points per line are the columns of its fan range) and then
/// computes the 4 knots from the 5 points without the per-column segment lookup; other blocks
/// take the scalar walk. Same knots, bit for bit, as the scalar version.
/// Parameter s in [0, 1] of the column ray tan theta = t on the segment i0 -> i1 of the line
/// (a, b per point, the projection's line coefficients): the exact intersection, clamped (end
/// tolerance). Written as selects so that the compiler emits maxsd / minsd, not branches; s is
/// finite or infinite, never NaN (a, b and t are finite). The scalar kernels and QuadMesher's
/// general walk share it, so their knots agree bit for bit.
inline double segmentParameter(const double* A, const double* B, std::size_t i0, std::size_t i1, double t) {
    const double f0 = B[i0] - A[i0] * t;
    const double f1 = B[i1] - A[i1] * t;
    const double den = f0 - f1;
    double s = den != 0.0 ? f0 / den : 0.0;
    s = s < 0.0 ? 0.0 : s;
    s = s > 1.0 ? 1.0 : s;
    return s;
}

bool singleRunKnots(const Eigen::Vector3f* pts, const float* quality, const double* A, const double* B,
                    const double* L, double maxGap2, std::size_t n, int dir, int kStart, const ColumnTables& tables,
                    std::int32_t* seg, const KnotRow& out, int& kLo, int& kHi, bool avx2);

}  // namespace qs::projection
