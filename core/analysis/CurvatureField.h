#pragma once
/// \file CurvatureField.h
/// Curvature sampled on a grid of rows x cols (the knots of a QuadGrid, or any us x vs parameter
/// grid), structure of arrays, row-major (index r * cols + c). Floats: 53 bytes per sample; the
/// second principal direction, shape index and curvedness follow from the stored values and are
/// computed on demand (dir2At, shapeIndexAt, curvednessAt), which keeps a fresh 1 M-sample field
/// 20 MB smaller (its first touch costs CPU time in page faults and zeroing).
/// Sign conventions as in Curvature.h (n = Su x Sv / |Su x Sv|, L = Suu.n, ...).

#include "core/analysis/Curvature.h"
#include "core/common/ProgressSink.h"
#include "core/nurbs/SurfaceFit.h"

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cstdint>
#include <vector>

namespace qs {

struct CurvatureField {
    int rows = 0, cols = 0;
    std::vector<std::uint8_t> valid;     ///< 1 where the values are defined
    std::vector<Eigen::Vector3f> point;  ///< surface point (mm)
    std::vector<Eigen::Vector3f> normal; ///< unit normal
    std::vector<float> gaussian;         ///< K (1/mm^2)
    std::vector<float> mean;             ///< H (1/mm)
    std::vector<float> k1, k2;           ///< principal curvatures, k1 >= k2 (1/mm)
    std::vector<Eigen::Vector3f> dir1;   ///< unit principal direction of k1

    /// Unit principal direction of k2 at sample i: normal x dir1 (zero for an invalid sample).
    Eigen::Vector3f dir2At(std::size_t i) const noexcept { return normal[i].cross(dir1[i]); }
    /// Koenderink shape index in [-1, 1] at sample i, from k1 and k2 (Curvature.h; 0 when invalid).
    float shapeIndexAt(std::size_t i) const noexcept;
    /// Curvedness sqrt((k1^2 + k2^2) / 2) in 1/mm at sample i (0 when invalid).
    float curvednessAt(std::size_t i) const noexcept;
    /// The whole arrays (size(), 0 at invalid samples), e.g. for a PLY scalar field.
    std::vector<float> shapeIndexValues() const;
    std::vector<float> curvednessValues() const;

    std::size_t size() const noexcept { return std::size_t(rows) * std::size_t(cols); }
    std::size_t index(int r, int c) const noexcept { return std::size_t(r) * std::size_t(cols) + std::size_t(c); }
    /// Sizes every array to rowCount x colCount and clears it (valid = 0, values 0).
    void resize(int rowCount, int colCount);
    /// Sizes every array without clearing: the storage is kept when it is large enough, values
    /// are unspecified. For producers that write every sample. Arrays of 2 MB or more that need new
    /// storage are advised for transparent huge pages before they are first touched (Linux
    /// madvise(MADV_HUGEPAGE); no effect where THP is off): the first touch of a fresh 1 M-sample
    /// field then cost 10-65 ms instead of 230-260 ms CPU in 18 700 4-KB page faults (measured
    /// for the former 73-byte samples).
    void reshape(int rowCount, int colCount);
    void set(std::size_t i, const CurvatureSample& s);
    std::size_t validCount() const noexcept;
};

struct SurfaceCurvatureParams {
    CurvatureOptions options;
    /// Worker threads (rows are split); 0 = std::thread::hardware_concurrency().
    int threads = 1;
};

/// Curvature at every (us[i], vs[j]) (GridEvaluator batch). Samples where the surface is
/// undefined or singular are invalid. Throws like GridEvaluator for parameters out of the domain.
/// Cancel: `progress` is polled (and given the fraction of rows done) once per block of about
/// 256 k samples per thread; when it asks to stop, the evaluation ends there and throws
/// qs::OperationCancelled (ProgressSink.h), with no partial field (`out` is left empty, 0 x 0).
/// The same holds for surfaceCurvatureAtKnots.
CurvatureField surfaceCurvatureOnGrid(const NurbsSurface& surface, const std::vector<double>& us,
                                      const std::vector<double>& vs, const SurfaceCurvatureParams& params = {},
                                      ProgressSink* progress = nullptr);

/// The same into `out`, whose storage is reused when it already holds us.size() x vs.size()
/// samples (repeated evaluation, e.g. after each refit, skips the allocation and first touch of
/// 53 MB per 1 M samples). Every sample of `out` is overwritten.
void surfaceCurvatureOnGrid(const NurbsSurface& surface, const std::vector<double>& us, const std::vector<double>& vs,
                            const SurfaceCurvatureParams& params, CurvatureField& out, ProgressSink* progress = nullptr);

/// Curvature at the grid knots of a fit (rowParams x colParams). A sample is valid where the
/// knot was measured (fit.knotMask) and the surface is defined there; with
/// `includeBridged`, also at unmeasured knots inside spans of the valid region (spanMask >= 1).
CurvatureField surfaceCurvatureAtKnots(const SurfaceFit& fit, const SurfaceCurvatureParams& params = {},
                                       bool includeBridged = false, ProgressSink* progress = nullptr);

/// The same into `out` (storage reused as for surfaceCurvatureOnGrid).
void surfaceCurvatureAtKnots(const SurfaceFit& fit, const SurfaceCurvatureParams& params, bool includeBridged,
                             CurvatureField& out, ProgressSink* progress = nullptr);

}  // namespace qs
