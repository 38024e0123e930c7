#pragma once
/// \file CurvatureModel.h
/// What the curvature inspection shows, without Qt or VTK: one mesh of a session, its
/// mesh-quadric curvature (core/analysis/MeshCurvature.h) and optionally a least-squares NURBS
/// fit with its curvature at the knots and a closest-point projector for probing. Built once
/// (expensive: run it on a worker), then read-only and safe to share between threads.

#include "core/analysis/CurvatureField.h"
#include "core/analysis/MeshCurvature.h"
#include "core/common/ProgressSink.h"
#include "core/mesh/QuadGrid.h"
#include "core/nurbs/LeastSquaresFit.h"
#include "core/nurbs/SurfaceFit.h"

#include <Eigen/Core>

#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace qs {
class SurfaceProjector;

namespace ui {

enum class CurvatureQuantity { Gaussian, Mean, K1, K2, ShapeIndex, Curvedness };
/// "K", "H", "k1", "k2", "shape index", "curvedness".
const char* curvatureQuantityName(CurvatureQuantity q) noexcept;
/// "1/mm^2" for K, "" for the shape index, "1/mm" otherwise.
const char* curvatureQuantityUnit(CurvatureQuantity q) noexcept;

/// Where the displayed values come from.
enum class CurvatureSource { Mesh, Surface };

/// One probed point. Through the surface: the click is projected onto the NURBS surface
/// (SurfaceProjector) and the values are those of curvatureAt(u, v); without a surface: the
/// values of the nearest valid knot of the mesh field.
struct ProbeSample {
    bool valid = false;
    std::string source;  ///< "surface" or "mesh"
    Eigen::Vector3d pickMm = Eigen::Vector3d::Zero();   ///< the clicked point on the mesh
    Eigen::Vector3d pointMm = Eigen::Vector3d::Zero();  ///< surface point (or knot)
    Eigen::Vector3d normal = Eigen::Vector3d::Zero();
    double gaussian = 0, mean = 0, k1 = 0, k2 = 0;
    double distanceMm = 0;  ///< |pick - point|
    double u = 0, v = 0;    ///< surface parameters (surface source) or row, column (mesh source)
};

/// Principal-direction glyphs: a subsampled set of valid knots with their unit principal
/// directions (dir1 along k1, dir2 along k2, k1 >= k2) and normals, and a segment length that
/// fits the sampling (about 0.8 of the distance between sampled knots).
struct DirectionGlyphs {
    std::vector<Eigen::Vector3d> points, dir1, dir2, normals;
    std::vector<double> k1, k2;
    double lengthMm = 0.0;
};

/// CSV with a header: index,source,x,y,z,nx,ny,nz,K,H,k1,k2,distance_mm,u,v (mm, 1/mm, 1/mm^2).
std::string probesToCsv(const std::vector<ProbeSample>& probes);

class CurvatureModel {
public:
    struct Params {
        MeshCurvatureParams mesh;
        /// Replace mesh's strides by the automatic window of the grid (meshCurvatureAuto: from
        /// its noise), so a dense noisy scan does not show the noise as curvature.
        bool autoMeshWindow = true;
        bool fitSurface = true;  ///< also fit a NURBS surface (probe through it)
        LsqFitParams fit;
    };

    /// Computes everything for `grid` (a copy is kept). Throws InvalidArgument when the grid has
    /// no valid knot; a failed surface fit leaves hasSurface() false and says why in surfaceMessage().
    /// Cancel (progress->cancelled()) takes effect within about 100 ms in every stage: the mesh
    /// curvature, the fit (inside a round too) and the surface curvature poll it per row block
    /// (they throw qs::OperationCancelled, caught here). A cancelled model has cancelled() true,
    /// surfaceMessage() "cancelled" and no result at all (empty fields, no surface), so nothing
    /// partial can be shown.
    static std::shared_ptr<const CurvatureModel> compute(QuadGrid grid, const Params& params,
                                                         ProgressSink* progress = nullptr);
    ~CurvatureModel();

    const QuadGrid& grid() const noexcept { return m_grid; }
    bool hasSurface() const noexcept { return m_fit != nullptr; }
    const SurfaceFit* surfaceFit() const noexcept { return m_fit.get(); }
    const std::string& surfaceMessage() const noexcept { return m_surfaceMessage; }
    bool cancelled() const noexcept { return m_cancelled; }
    /// Field of a source (Surface falls back to Mesh without a surface).
    const CurvatureField& field(CurvatureSource source) const noexcept;

    /// Per-knot values of `q` (row-major, NaN where invalid).
    std::vector<float> values(CurvatureQuantity q, CurvatureSource source) const;
    /// [lowQuantile, highQuantile] quantiles of the valid values; (0, 0) when there is none.
    std::pair<double, double> robustRange(CurvatureQuantity q, CurvatureSource source,
                                          double lowQuantile = 0.02, double highQuantile = 0.98) const;
    /// Counts of valid values in `bins` equal bins over [lo, hi]; values outside go to the end bins.
    std::vector<int> histogram(CurvatureQuantity q, CurvatureSource source, double lo, double hi, int bins) const;

    /// Glyphs at every `stride`-th knot in both grid directions (stride 0: chosen so that at most
    /// about maxPerSide knots per side are used), valid knots with finite directions only.
    DirectionGlyphs directionGlyphs(CurvatureSource source, int stride = 0, int maxPerSide = 32) const;

    /// Probes at a point picked on the mesh (mm). Invalid when nothing is defined near it.
    ProbeSample probe(const Eigen::Vector3d& pickMm) const;

private:
    CurvatureModel() = default;
    QuadGrid m_grid;
    CurvatureField m_meshField, m_surfaceField;
    std::unique_ptr<SurfaceFit> m_fit;
    std::unique_ptr<SurfaceProjector> m_projector;
    std::string m_surfaceMessage;
    bool m_cancelled = false;
};

}  // namespace ui
}  // namespace qs
