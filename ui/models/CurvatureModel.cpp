#include "ui/models/CurvatureModel.h"

#include "core/analysis/Curvature.h"
#include "core/analysis/SurfaceProjector.h"
#include "core/common/Error.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

namespace qs::ui {

const char* curvatureQuantityName(CurvatureQuantity q) noexcept {
    switch (q) {
        case CurvatureQuantity::Gaussian: return "K";
        case CurvatureQuantity::Mean: return "H";
        case CurvatureQuantity::K1: return "k1";
        case CurvatureQuantity::K2: return "k2";
        case CurvatureQuantity::ShapeIndex: return "shape index";
        case CurvatureQuantity::Curvedness: return "curvedness";
    }
    return "?";
}

const char* curvatureQuantityUnit(CurvatureQuantity q) noexcept {
    if (q == CurvatureQuantity::Gaussian) return "1/mm^2";
    if (q == CurvatureQuantity::ShapeIndex) return "";
    return "1/mm";
}

std::string probesToCsv(const std::vector<ProbeSample>& probes) {
    std::string out = "index,source,x,y,z,nx,ny,nz,K,H,k1,k2,distance_mm,u,v\n";
    char line[512];
    for (std::size_t i = 0; i < probes.size(); ++i) {
        const ProbeSample& p = probes[i];
        std::snprintf(line, sizeof line, "%zu,%s,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.9g,%.9g,%.9g,%.9g,%.6f,%.9g,%.9g\n", i,
                      p.valid ? p.source.c_str() : "none", p.pointMm.x(), p.pointMm.y(), p.pointMm.z(), p.normal.x(),
                      p.normal.y(), p.normal.z(), p.gaussian, p.mean, p.k1, p.k2, p.distanceMm, p.u, p.v);
        out += line;
    }
    return out;
}

CurvatureModel::~CurvatureModel() = default;

std::shared_ptr<const CurvatureModel> CurvatureModel::compute(QuadGrid grid, const Params& params,
                                                              ProgressSink* progress) {
    if (grid.validCount() == 0) throw InvalidArgument("curvature: the mesh has no valid knot");
    std::shared_ptr<CurvatureModel> m(new CurvatureModel);
    m->m_grid = std::move(grid);
    // A cancelled model holds no result (no partial field, no surface): cancelled() is true.
    auto cancelled = [&m] {
        m->m_meshField = CurvatureField();
        m->m_surfaceField = CurvatureField();
        m->m_fit.reset();
        m->m_projector.reset();
        m->m_cancelled = true;
        m->m_surfaceMessage = "cancelled";
        return m;
    };
    try {
        const MeshCurvatureParams mesh = params.autoMeshWindow ? meshCurvatureAuto(m->m_grid, params.mesh) : params.mesh;
        meshCurvature(m->m_grid, mesh, m->m_meshField, progress);
    } catch (const OperationCancelled&) {
        return cancelled();
    }
    if (isCancelled(progress)) return cancelled();
    if (params.fitSurface) {
        try {
            m->m_fit = std::make_unique<SurfaceFit>(fitLeastSquares(m->m_grid, params.fit, progress));
            if (m->m_fit->stop == FitStop::Cancelled || isCancelled(progress)) return cancelled();
            surfaceCurvatureAtKnots(*m->m_fit, {}, false, m->m_surfaceField, progress);
            m->m_projector = std::make_unique<SurfaceProjector>(m->m_fit->surface);
            m->m_surfaceMessage = m->m_fit->message;
        } catch (const OperationCancelled&) {
            return cancelled();
        } catch (const std::exception& e) {
            m->m_fit.reset();
            m->m_projector.reset();
            m->m_surfaceMessage = std::string("no surface: ") + e.what();
        }
    }
    return m;
}

const CurvatureField& CurvatureModel::field(CurvatureSource source) const noexcept {
    return source == CurvatureSource::Surface && m_fit ? m_surfaceField : m_meshField;
}

std::vector<float> CurvatureModel::values(CurvatureQuantity q, CurvatureSource source) const {
    const CurvatureField& f = field(source);
    const std::vector<float>* src = nullptr;
    std::vector<float> derived;  // shape index and curvedness are not stored in the field
    switch (q) {
        case CurvatureQuantity::Gaussian: src = &f.gaussian; break;
        case CurvatureQuantity::Mean: src = &f.mean; break;
        case CurvatureQuantity::K1: src = &f.k1; break;
        case CurvatureQuantity::K2: src = &f.k2; break;
        case CurvatureQuantity::ShapeIndex: src = &(derived = f.shapeIndexValues()); break;
        case CurvatureQuantity::Curvedness: src = &(derived = f.curvednessValues()); break;
    }
    std::vector<float> out(f.size(), std::numeric_limits<float>::quiet_NaN());
    for (std::size_t i = 0; i < f.size() && src && i < src->size(); ++i)
        if (f.valid[i] && std::isfinite((*src)[i])) out[i] = (*src)[i];
    return out;
}

std::pair<double, double> CurvatureModel::robustRange(CurvatureQuantity q, CurvatureSource source, double lowQ,
                                                      double highQ) const {
    std::vector<float> v = values(q, source);
    v.erase(std::remove_if(v.begin(), v.end(), [](float x) { return !std::isfinite(x); }), v.end());
    if (v.empty()) return {0.0, 0.0};
    auto at = [&](double quant) {
        const std::size_t k = std::min(v.size() - 1, std::size_t(std::clamp(quant, 0.0, 1.0) * double(v.size() - 1)));
        std::nth_element(v.begin(), v.begin() + std::ptrdiff_t(k), v.end());
        return double(v[k]);
    };
    return {at(lowQ), at(highQ)};
}

std::vector<int> CurvatureModel::histogram(CurvatureQuantity q, CurvatureSource source, double lo, double hi,
                                           int bins) const {
    std::vector<int> h(std::size_t(std::max(bins, 1)), 0);
    if (!(hi > lo)) return h;
    for (float x : values(q, source)) {
        if (!std::isfinite(x)) continue;
        const double t = (double(x) - lo) / (hi - lo);
        const int b = std::clamp(int(std::floor(t * double(h.size()))), 0, int(h.size()) - 1);
        ++h[std::size_t(b)];
    }
    return h;
}

DirectionGlyphs CurvatureModel::directionGlyphs(CurvatureSource source, int stride, int maxPerSide) const {
    const CurvatureField& f = field(source);
    DirectionGlyphs g;
    if (f.rows <= 0 || f.cols <= 0 || f.dir1.size() != f.size() || f.normal.size() != f.size()) return g;
    if (stride <= 0) stride = std::max(1, (std::max(f.rows, f.cols) + std::max(maxPerSide, 1) - 1) / std::max(maxPerSide, 1));
    double spacingSum = 0.0;
    std::size_t spacingCount = 0;
    for (int r = 0; r < f.rows; r += stride) {
        for (int c = 0; c < f.cols; c += stride) {
            const std::size_t i = f.index(r, c);
            const Eigen::Vector3f dir2 = f.dir2At(i);
            if (!f.valid[i] || !f.dir1[i].allFinite() || !dir2.allFinite() || f.dir1[i].squaredNorm() < 0.25f) continue;
            g.points.push_back(f.point[i].cast<double>());
            g.dir1.push_back(f.dir1[i].cast<double>().normalized());
            g.dir2.push_back(dir2.cast<double>().normalized());
            g.normals.push_back(f.normal[i].cast<double>());
            g.k1.push_back(f.k1[i]);
            g.k2.push_back(f.k2[i]);
            if (c + stride < f.cols && f.valid[f.index(r, c + stride)]) {
                spacingSum += double((f.point[f.index(r, c + stride)] - f.point[i]).norm());
                ++spacingCount;
            }
        }
    }
    g.lengthMm = spacingCount ? 0.8 * spacingSum / double(spacingCount) : 1.0;
    return g;
}

ProbeSample CurvatureModel::probe(const Eigen::Vector3d& pick) const {
    ProbeSample s;
    s.pickMm = pick;
    if (!pick.allFinite()) return s;
    if (m_projector) {
        const ProjectionResult r = m_projector->project(pick);
        if (r.found) {
            const CurvatureSample c = curvatureAt(m_fit->surface, r.u, r.v);
            if (c.valid) {
                s.valid = true;
                s.source = "surface";
                s.pointMm = c.point;
                s.normal = c.normal;
                s.gaussian = c.gaussian;
                s.mean = c.mean;
                s.k1 = c.k1;
                s.k2 = c.k2;
                s.distanceMm = r.distanceMm;
                s.u = r.u;
                s.v = r.v;
                return s;
            }
        }
    }
    // Nearest valid knot of the mesh field (linear scan: a probe is a single click).
    const CurvatureField& f = m_meshField;
    double best = std::numeric_limits<double>::infinity();
    std::size_t bestIndex = 0;
    for (std::size_t i = 0; i < f.size(); ++i) {
        if (!f.valid[i]) continue;
        const double d = (f.point[i].cast<double>() - pick).squaredNorm();
        if (d < best) best = d, bestIndex = i;
    }
    if (!std::isfinite(best)) return s;
    s.valid = true;
    s.source = "mesh";
    s.pointMm = f.point[bestIndex].cast<double>();
    s.normal = f.normal[bestIndex].cast<double>();
    s.gaussian = f.gaussian[bestIndex];
    s.mean = f.mean[bestIndex];
    s.k1 = f.k1[bestIndex];
    s.k2 = f.k2[bestIndex];
    s.distanceMm = std::sqrt(best);
    s.u = double(bestIndex / std::size_t(std::max(f.cols, 1)));
    s.v = double(bestIndex % std::size_t(std::max(f.cols, 1)));
    return s;
}

}  // namespace qs::ui
