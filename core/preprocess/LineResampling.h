#pragma once
/// \file LineResampling.h
/// Cubic least-squares B-spline of a scanline run with knot refinement, and its resampling. Internal to core/preprocess.

#include "core/preprocess/PreprocessCommon.h"
#include "core/preprocess/ScanlinePreprocess.h"

namespace qs::pre {

/// One span of the curve in power form, C(t) = a + t (b + t (c + t d)), t in [0, 1] over
/// [U_s, U_s+1]: evaluation and derivatives without basis functions.
struct SpanPoly {
    Vec3 a, b, c, d;
    double u0 = 0, u1 = 0;
    Vec3 at(double t) const { return a + t * (b + t * (c + t * d)); }
    Vec3 deriv(double t) const { return b + t * (2.0 * c + t * 3.0 * d); }  // dC/dt
};

/// The points [begin, end) of one knot span (the parameters are sorted, so they are consecutive).
struct SpanRun {
    int span = 0;
    std::size_t begin = 0, end = 0;
    std::size_t nOff = 0;  // its basis values in FitBuffers::N (4 per point, or blocked: spanFitFma)
};

/// Buffers of the resampling, reused between runs and lines.
struct FitBuffers {
    std::vector<SpanRun> spanRuns;  // of the current round (evalBasis)
    std::vector<double> u, N, Wn, U, A, R, interior, add, spanErr, cum, tgt, tk, d2, inv, invSeg, wBase, wSlope;
    std::vector<float> wOut;
    std::vector<int> span, spanCount;
    std::vector<std::size_t> kStart;  // sampling: first sample of each table interval
    std::vector<Vec3> P;
    std::vector<SpanPoly> polys;
};

/// What fitRun reached: the largest deviation (mm), the pole count and why it stopped.
struct RunFit {
    double maxDev = 0;
    int poles = 0;
    ResampleStop stop = ResampleStop::Converged;
};

constexpr int kDeg = 3;

/// Fits the run and refines the knots; on success f holds the curve (polys built).
RunFit fitRun(const Vec3* p, const float* w, std::size_t m, const ResampleParams& rp, FitBuffers& f);

// Fit kernels (LineFitSolve.cpp), used by fitRun's rounds:
/// Spans of the m parameters f.u for the knots f.U (f.spanRuns) and, for the plain kernels
/// (!fma), the basis values per point in f.N.
void evalBasis(FitBuffers& f, std::size_t m, int nPoles, bool fma);
/// The poles f.P of the weighted least-squares fit of the m points p (weights w or null).
void solveFit(FitBuffers& f, const Vec3* p, const float* w, bool fma);
/// The span polynomials f.polys of the fitted curve.
void buildPolys(FitBuffers& f);
#ifdef QS_HAVE_FMA_PATH
/// Chord-length parameters of the m packed points before normalisation (AVX2 + FMA).
__attribute__((noinline, target("avx2,fma"))) void chordParamsAvx2(std::size_t m, const double* xyz, double* u);
/// Largest squared deviation of the cnt points of one span from the curve (AVX2 + FMA).
__attribute__((noinline, target("avx2,fma"))) double spanDeviationsBlockedFma(std::size_t cnt, std::size_t avail,
                                                                             const double* Nb, const double* P,
                                                                             const double* u, const Vec3* p);
#endif

/// Samples the fitted curve of a run at regular arc-length or projection-angle spacing into
/// outP/outW (appended, or into the given organized cells), the points as floats (each
/// coordinate the cast of the curve's double value).
void sampleRun(const Scanline& line, const float* w, std::size_t m, double spacing, bool angle,
               FitBuffers& f, std::vector<Eigen::Vector3f>& outP, std::vector<float>& outW, bool haveW, std::size_t* cells);

}  // namespace qs::pre
