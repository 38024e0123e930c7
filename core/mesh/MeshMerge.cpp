#include "core/mesh/MeshMerge.h"

#include "core/common/Error.h"
#include "core/common/Format.h"
#include "core/mesh/MeshBoundary.h"
#include "core/mesh/TriangleHashGrid.h"
#include "core/nurbs/LeastSquaresFit.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <utility>

namespace qs {

namespace {

using Tri = std::array<std::uint32_t, 3>;
constexpr std::uint32_t kNone = std::numeric_limits<std::uint32_t>::max();

struct Part {
    const QuadGrid* grid = nullptr;
    std::vector<Eigen::Vector3f> world;  // per knot, common frame (valid knots only meaningful)
    std::vector<Tri> tris;               // knot indices, the grid's own winding
    std::vector<Eigen::Vector3f> normal; // per knot, area-weighted, common frame, own winding
    std::vector<float> decisionWeight;   // per knot, windowed mean weight
    std::vector<std::uint8_t> used;      // knot used by a triangle
    std::vector<std::uint8_t> keep;
    std::vector<std::uint8_t> overlap;
    std::unique_ptr<TriangleHashGrid> index;
    Eigen::AlignedBox3d box;
    double medianEdgeMm = 0.0;
};

void checkParams(const MergeParams& p) {
    auto bad = [](const std::string& what, double v, const char* range) {
        throw InvalidArgument("mergeMeshes: " + what + " must be " + range + ", got " + formatNumber(v, 6));
    };
    if (!(p.overlapDistanceMm > 0.0) || !std::isfinite(p.overlapDistanceMm)) bad("overlapDistanceMm", p.overlapDistanceMm, "> 0");
    if (!(p.normalAngleDeg > 0.0 && p.normalAngleDeg <= 90.0)) bad("normalAngleDeg", p.normalAngleDeg, "in (0, 90]");
    if (!(p.seamMaxGapMm > 0.0) || !std::isfinite(p.seamMaxGapMm)) bad("seamMaxGapMm", p.seamMaxGapMm, "> 0");
    if (p.maxGapKnots < 1) bad("maxGapKnots", p.maxGapKnots, ">= 1");
    if (p.weightWindowKnots < 0 || p.weightWindowKnots > 64) bad("weightWindowKnots", p.weightWindowKnots, "in [0, 64]");
    if (!(p.weightTieTolerance >= 0.0 && p.weightTieTolerance < 1.0)) bad("weightTieTolerance", p.weightTieTolerance, "in [0, 1)");
    if (!(p.maxScaleRatio == 0.0 || (p.maxScaleRatio > 1.0 && std::isfinite(p.maxScaleRatio))))
        bad("maxScaleRatio", p.maxScaleRatio, "0 (off) or > 1");
}

void checkPose(const Eigen::Isometry3d& t, std::size_t i) {
    const Eigen::Matrix4d& m = t.matrix();
    if (!m.allFinite()) throw InvalidArgument("mergeMeshes: input " + std::to_string(i) + ": the pose has a non-finite entry");
    const Eigen::Matrix3d r = t.linear();
    const double orth = (r.transpose() * r - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
    if (orth > 1e-6 || r.determinant() < 0.0 || (m.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).cwiseAbs().maxCoeff() > 1e-12)
        throw InvalidArgument("mergeMeshes: input " + std::to_string(i) + ": the pose is not a rigid motion (|R^T R - I| = " +
                              formatNumber(orth, 3) + ", det R = " + formatNumber(r.determinant(), 6) + ")");
}

/// Mean weight of the valid knots in the (2w+1)^2 window: the decision follows regions, not single
/// noisy knots.
std::vector<float> windowedWeights(const QuadGrid& g, int w) {
    if (w == 0) return g.weights();
    std::vector<float> out(g.knotCount(), 0.0f);
    for (int r = 0; r < g.rows(); ++r)
        for (int c = 0; c < g.cols(); ++c) {
            if (!g.valid(r, c)) continue;
            double sum = 0.0;
            int n = 0;
            for (int rr = std::max(0, r - w); rr <= std::min(g.rows() - 1, r + w); ++rr)
                for (int cc = std::max(0, c - w); cc <= std::min(g.cols() - 1, c + w); ++cc)
                    if (g.valid(rr, cc)) {
                        sum += double(g.weight(rr, cc));
                        ++n;
                    }
            out[g.index(r, c)] = float(sum / double(n));
        }
    return out;
}

Eigen::Vector3d faceNormal(const std::vector<Eigen::Vector3f>& v, const Tri& t) {
    const Eigen::Vector3d a = v[t[0]].cast<double>();
    return (v[t[1]].cast<double>() - a).cross(v[t[2]].cast<double>() - a);
}

void preparePart(Part& part, const QuadGrid& g, const Eigen::Isometry3d& pose, std::size_t i, const MergeParams& params) {
    part.grid = &g;
    // The shadowed-edge test needs the rows' laser origins; a grid read from a mesh file or a range
    // image has none (lineId -1), and the test against a made-up origin would cut healthy edges.
    TriangulationParams tp = params.triangulation;
    for (int r = 0; r < g.rows() && tp.shadowAngleDeg > 0.0; ++r)
        if (g.rowInfo(r).lineId < 0) tp.shadowAngleDeg = 0.0;
    part.tris = triangulateGrid(g, tp);
    if (part.tris.empty())
        throw InvalidArgument("mergeMeshes: input " + std::to_string(i) + " (" + std::to_string(g.rows()) + " x " +
                              std::to_string(g.cols()) + " grid, " + std::to_string(g.validCount()) +
                              " valid knots) has no triangle to merge");
    const std::size_t n = g.knotCount();
    part.world.assign(n, Eigen::Vector3f::Zero());
    part.used.assign(n, 0);
    for (const Tri& t : part.tris)
        for (std::uint32_t k : t) part.used[k] = 1;
    part.box.setEmpty();
    for (std::size_t k = 0; k < n; ++k) {
        if (!part.used[k]) continue;
        const Eigen::Vector3f& p = g.positions()[k];
        if (!p.allFinite())
            throw InvalidArgument("mergeMeshes: input " + std::to_string(i) + ": knot " + std::to_string(k) +
                                  " is valid but not finite");
        const Eigen::Vector3d w = pose * p.cast<double>();
        part.world[k] = w.cast<float>();
        part.box.extend(w);
    }
    part.normal.assign(n, Eigen::Vector3f::Zero());
    std::vector<double> edges;
    const std::size_t stride = std::max<std::size_t>(1, part.tris.size() / 4096);
    for (std::size_t f = 0; f < part.tris.size(); ++f) {
        const Tri& t = part.tris[f];
        const Eigen::Vector3f nf = faceNormal(part.world, t).cast<float>();
        for (std::uint32_t k : t) part.normal[k] += nf;
        if (f % stride == 0) edges.push_back(double((part.world[t[1]] - part.world[t[0]]).norm()));
    }
    for (auto& v : part.normal) {
        const float len = v.norm();
        v = len > 0.0f ? Eigen::Vector3f(v / len) : Eigen::Vector3f::Zero();
    }
    std::nth_element(edges.begin(), edges.begin() + std::ptrdiff_t(edges.size() / 2), edges.end());
    part.medianEdgeMm = edges[edges.size() / 2];
    part.decisionWeight = windowedWeights(g, params.weightWindowKnots);
    part.keep = part.used;
    part.overlap.assign(n, 0);
}

void checkUnits(const std::vector<Part>& parts, double maxRatio) {
    if (maxRatio == 0.0 || parts.size() < 2) return;
    auto check = [&](auto measure, const char* what) {
        std::size_t lo = 0, hi = 0;
        for (std::size_t i = 1; i < parts.size(); ++i) {
            if (measure(parts[i]) < measure(parts[lo])) lo = i;
            if (measure(parts[i]) > measure(parts[hi])) hi = i;
        }
        const double a = measure(parts[lo]), b = measure(parts[hi]);
        if (!(b <= maxRatio * std::max(a, 1e-300)))
            throw InvalidArgument("mergeMeshes: inputs " + std::to_string(lo) + " and " + std::to_string(hi) +
                                  " look like different units: " + what + " " + formatNumber(a, 6) + " vs " +
                                  formatNumber(b, 6) + " (ratio " + formatNumber(b / std::max(a, 1e-300), 4) +
                                  " > maxScaleRatio " + formatNumber(maxRatio, 6) + "); convert them to mm first");
    };
    check([](const Part& p) { return p.medianEdgeMm; }, "median edge length");
    check([](const Part& p) { return p.box.diagonal().norm(); }, "bounding-box diagonal");
}

/// The part's grid with its small gaps evaluated on a least-squares surface where no other part
/// measured the surface (nullopt when nothing was filled).
std::optional<QuadGrid> closeGapsFromSurface(const std::vector<Part>& parts, std::size_t i, const Eigen::Isometry3d& pose,
                                             const MergeParams& params, MergePartStats& stats) {
    const QuadGrid& g = *parts[i].grid;
    std::vector<std::size_t> gapSize;
    for (std::size_t k = 0; k < g.knotCount(); ++k) {
        const std::int32_t id = g.gapIds()[k];
        if (id < 0 || g.validity()[k]) continue;
        if (gapSize.size() <= std::size_t(id)) gapSize.resize(std::size_t(id) + 1, 0);
        ++gapSize[std::size_t(id)];
    }
    bool any = false;
    for (std::size_t n : gapSize) any = any || (n > 0 && n <= std::size_t(params.maxGapKnots));
    if (!any) return std::nullopt;
    SurfaceFit fit;
    try {
        fit = fitLeastSquares(g, LsqFitParams{});
    } catch (const InvalidArgument& e) {
        stats.gapFitFailed = true;
        stats.gapFitMessage = e.what();
        return std::nullopt;
    }
    QuadGrid out = g;
    for (int r = 0; r < g.rows(); ++r)
        for (int c = 0; c < g.cols(); ++c) {
            const std::int32_t id = g.gapId(r, c);
            if (id < 0 || g.valid(r, c) || gapSize[std::size_t(id)] > std::size_t(params.maxGapKnots)) continue;
            const double u = fit.rowParams[std::size_t(r)], v = fit.colParams[std::size_t(c)];
            // Not restricted to fit.spanValidAt: the smoothness term bridges spans without data, and
            // the gap id already says the knot lies inside the scanned region.
            SurfaceDerivatives d;
            if (!fit.surface.evaluate(u, v, d, 0) || !d.valid || !d.p.allFinite()) continue;
            const Eigen::Vector3d w = pose * d.p;
            bool covered = false;
            for (std::size_t j = 0; j < parts.size() && !covered; ++j)
                covered = j != i && parts[j].box.exteriorDistance(w) <= params.overlapDistanceMm &&
                          parts[j].index->closest(w, params.overlapDistanceMm).found;
            if (covered) continue;
            out.setKnot(r, c, d.p.cast<float>(), 0.0f);  // keeps its gap id: flagged synthetic
            ++stats.gapKnotsFilled;
        }
    if (stats.gapKnotsFilled == 0) return std::nullopt;
    return out;
}

/// Marks duplicates: knots of each part that another part measured better; returns the winding votes
/// (sum of the signs of normal dot products) per ordered pair.
std::vector<long long> findOverlaps(std::vector<Part>& parts, const MergeParams& params, ProgressSink* progress,
                                    bool& cancelled) {
    const std::size_t np = parts.size();
    std::vector<long long> votes(np * np, 0);
    const double cosMax = std::cos(params.normalAngleDeg * M_PI / 180.0);
    const double d = params.overlapDistanceMm;
    for (std::size_t i = 0; i < np; ++i) {
        if (isCancelled(progress)) {
            cancelled = true;
            return votes;
        }
        reportProgress(progress, 0.2 + 0.6 * double(i) / double(np), "merging");
        Part& a = parts[i];
        for (std::size_t k = 0; k < a.world.size(); ++k) {
            if (!a.used[k]) continue;
            const Eigen::Vector3d p = a.world[k].cast<double>();
            for (std::size_t j = 0; j < np && a.keep[k]; ++j) {
                if (j == i) continue;
                const Part& b = parts[j];
                if (b.box.exteriorDistance(p) > d) continue;
                const TriangleHashGrid::Hit hit = b.index->closest(p, d);
                if (!hit.found) continue;
                const Tri& t = b.tris[hit.face];
                const Eigen::Vector3d nt = faceNormal(b.world, t);
                const Eigen::Vector3d nk = a.normal[k].cast<double>();
                const double len = nt.norm() * nk.norm();
                if (len > 0.0) {
                    const double c = nt.dot(nk) / len;
                    if (std::abs(c) < cosMax) continue;
                    votes[i * np + j] += c > 0.0 ? 1 : -1;
                }
                a.overlap[k] = 1;
                const double wb = hit.barycentric[0] * b.decisionWeight[t[0]] + hit.barycentric[1] * b.decisionWeight[t[1]] +
                                  hit.barycentric[2] * b.decisionWeight[t[2]];
                const double wa = a.decisionWeight[k];
                const bool tie = std::abs(wb - wa) <= params.weightTieTolerance;
                if ((tie && j < i) || (!tie && wb > wa)) a.keep[k] = 0;
            }
        }
    }
    return votes;
}

/// Winding of each part relative to part 0 (or to the first part of its overlap cluster).
std::vector<bool> orientParts(std::size_t np, const std::vector<long long>& votes) {
    std::vector<bool> flip(np, false), seen(np, false);
    for (std::size_t root = 0; root < np; ++root) {
        if (seen[root]) continue;
        seen[root] = true;
        std::vector<std::size_t> stack{root};
        while (!stack.empty()) {
            const std::size_t i = stack.back();
            stack.pop_back();
            for (std::size_t j = 0; j < np; ++j) {
                const long long v = votes[i * np + j] + votes[j * np + i];
                if (seen[j] || v == 0) continue;
                seen[j] = true;
                flip[j] = flip[i] != (v < 0);
                stack.push_back(j);
            }
        }
    }
    return flip;
}

/// Zips the strips between facing border chains of different parts (Turk & Levoy's zipper on the
/// kept borders): for each border run of part i whose vertices have a border vertex of part j > i
/// within seamMaxGapMm, the facing run of part j (walked against its own direction, since consistently
/// wound neighbours run opposite along a seam) is joined by a shortest-diagonal strip.
std::size_t stitchSeams(MergeResult& r, std::size_t np, const MergeParams& params, std::size_t& seams) {
    const std::size_t nv = r.mesh.vertices.size();
    const MeshBoundary boundary = meshBoundary(r.mesh.faces, nv);
    const auto& verts = r.mesh.vertices;
    // Position of each border vertex in its loop (first occurrence).
    std::vector<std::uint32_t> loopOf(nv, kNone), posOf(nv, kNone);
    for (std::size_t l = 0; l < boundary.loops.size(); ++l)
        for (std::size_t k = 0; k < boundary.loops[l].size(); ++k) {
            const std::uint32_t v = boundary.loops[l][k];
            if (loopOf[v] == kNone) {
                loopOf[v] = std::uint32_t(l);
                posOf[v] = std::uint32_t(k);
            }
        }
    // Border vertices of each part as point "triangles" for nearest-vertex queries.
    std::vector<std::vector<Tri>> points(np);
    for (std::uint32_t v = 0; v < nv; ++v)
        if (loopOf[v] != kNone) points[r.part[v]].push_back({v, v, v});
    std::vector<std::unique_ptr<TriangleHashGrid>> index(np);
    for (std::size_t p = 0; p < np; ++p)
        if (!points[p].empty()) index[p] = std::make_unique<TriangleHashGrid>(verts, points[p], 2.0 * params.seamMaxGapMm);
    auto nearest = [&](std::uint32_t v, std::size_t part) -> std::uint32_t {
        if (!index[part]) return kNone;
        const TriangleHashGrid::Hit h = index[part]->closest(verts[v].cast<double>(), params.seamMaxGapMm);
        return h.found ? points[part][h.face][0] : kNone;
    };
    auto dist = [&](std::uint32_t a, std::uint32_t b) { return double((verts[a] - verts[b]).norm()); };
    std::set<std::pair<std::uint32_t, std::uint32_t>> consumed;  // border half-edges already zipped
    std::vector<Tri> added;

    for (std::size_t l = 0; l < boundary.loops.size(); ++l) {
        const std::vector<std::uint32_t>& loop = boundary.loops[l];
        const std::size_t n = loop.size();
        if (n < 2) continue;
        const std::size_t pi = r.part[loop[0]];
        for (std::size_t pj = pi + 1; pj < np; ++pj) {
            std::vector<std::uint32_t> match(n);
            std::size_t matched = 0;
            for (std::size_t k = 0; k < n; ++k) {
                match[k] = nearest(loop[k], pj);
                matched += match[k] != kNone;
            }
            if (matched < 2) continue;
            // Runs of matched positions (cyclic); a fully matched loop is one closed run.
            std::vector<std::pair<std::size_t, std::size_t>> runs;  // (start, length)
            const bool closed = matched == n;
            if (closed) {
                runs.emplace_back(0, n);
            } else {
                std::size_t start = 0;
                while (match[start] != kNone) ++start;  // an unmatched position exists
                for (std::size_t s = 0; s < n; ++s) {
                    const std::size_t k = (start + s) % n;
                    if (match[k] == kNone) continue;
                    if (!runs.empty() && (runs.back().first + runs.back().second) % n == k) ++runs.back().second;
                    else runs.emplace_back(k, 1);
                }
            }
            for (auto [s, len] : runs) {
                std::vector<std::uint32_t> a, b;
                if (closed) {
                    for (std::size_t k = 0; k <= n; ++k) a.push_back(loop[k % n]);
                } else {
                    // Trim the run's ends while they map to the same vertex as their neighbour: a corner
                    // of the other border that would only get a fan of slivers along the outer edge.
                    while (len > 2 && match[s] == match[(s + 1) % n]) s = (s + 1) % n, --len;
                    while (len > 2 && match[(s + len - 1) % n] == match[(s + len - 2) % n]) --len;
                    if (len < 2) continue;
                    for (std::size_t k = 0; k < len; ++k) a.push_back(loop[(s + k) % n]);
                }
                const std::uint32_t jStart = match[s], jEnd = closed ? jStart : match[(s + len - 1) % n];
                if (loopOf[jStart] != loopOf[jEnd]) continue;
                const std::vector<std::uint32_t>& lj = boundary.loops[loopOf[jStart]];
                const std::size_t m = lj.size();
                // Walk part j's loop backwards from jStart to jEnd; a walk much longer than the run means
                // the chains do not face each other.
                std::size_t p = posOf[jStart];
                b.push_back(lj[p]);
                const std::size_t limit = closed ? m : std::min(m, 3 * len + 8);
                bool ok = true;
                for (std::size_t step = 0;; ++step) {
                    if (!closed && lj[p] == jEnd) break;
                    if (step >= limit) {
                        ok = closed && lj[p] == jStart;
                        break;
                    }
                    p = (p + m - 1) % m;
                    b.push_back(lj[p]);
                    if (closed && lj[p] == jStart) break;
                }
                if (!ok || b.size() < 2 || (closed && b.back() != jStart)) continue;
                // Every vertex of the facing chain must face part i's border.
                bool faces = true;
                for (std::uint32_t v : b) faces = faces && nearest(v, pi) != kNone;
                if (!faces) continue;
                bool fresh = true;
                for (std::size_t k = 0; k + 1 < a.size(); ++k) fresh = fresh && !consumed.count({a[k], a[k + 1]});
                for (std::size_t k = 0; k + 1 < b.size(); ++k) fresh = fresh && !consumed.count({b[k + 1], b[k]});
                if (!fresh) continue;
                for (std::size_t k = 0; k + 1 < a.size(); ++k) consumed.insert({a[k], a[k + 1]});
                for (std::size_t k = 0; k + 1 < b.size(); ++k) consumed.insert({b[k + 1], b[k]});
                // Shortest-diagonal strip; windings continue part i's (its border edge a_k -> a_k+1 is
                // used reversed by the new triangle, part j's b_k+1 -> b_k likewise).
                std::size_t ia = 0, ib = 0;
                while (ia + 1 < a.size() || ib + 1 < b.size()) {
                    const bool advanceA =
                        ib + 1 >= b.size() || (ia + 1 < a.size() && dist(a[ia + 1], b[ib]) <= dist(a[ia], b[ib + 1]));
                    if (advanceA) {
                        added.push_back({a[ia + 1], a[ia], b[ib]});
                        ++ia;
                    } else {
                        added.push_back({b[ib], b[ib + 1], a[ia]});
                        ++ib;
                    }
                }
                ++seams;
            }
        }
    }
    r.mesh.faces.insert(r.mesh.faces.end(), added.begin(), added.end());
    return added.size();
}

}  // namespace

std::size_t MergeResult::duplicatesRemoved() const noexcept {
    std::size_t n = 0;
    for (const auto& p : parts) n += p.duplicatesRemoved;
    return n;
}

const char* mergeStopName(MergeResult::Stop stop) noexcept {
    switch (stop) {
        case MergeResult::Stop::Completed: return "completed";
        case MergeResult::Stop::Cancelled: return "cancelled";
    }
    return "unknown";
}

MergeResult mergeMeshes(const std::vector<MergeInput>& inputs, const MergeParams& params, ProgressSink* progress) {
    checkParams(params);
    if (inputs.empty()) throw InvalidArgument("mergeMeshes: no input to merge");
    for (std::size_t i = 0; i < inputs.size(); ++i) checkPose(inputs[i].pose, i);
    MergeResult r;
    auto cancelledResult = [] {
        MergeResult c;
        c.stop = MergeResult::Stop::Cancelled;
        return c;
    };
    const std::size_t np = inputs.size();
    std::vector<Part> parts(np);
    for (std::size_t i = 0; i < np; ++i) {
        if (isCancelled(progress)) return cancelledResult();
        reportProgress(progress, 0.1 * double(i) / double(np), "merging");
        preparePart(parts[i], inputs[i].grid, inputs[i].pose, i, params);
    }
    checkUnits(parts, params.maxScaleRatio);
    auto buildIndex = [&](Part& p) {
        const double cell = std::max(params.overlapDistanceMm, 2.0 * p.medianEdgeMm);
        p.index = std::make_unique<TriangleHashGrid>(p.world, p.tris, cell);
    };
    for (Part& p : parts) buildIndex(p);
    r.parts.resize(np);
    std::vector<QuadGrid> filled(np);  // storage of the gap-closed grids (parts point into it)
    if (params.closeGapsWithNurbs) {
        // Coverage is judged against the other parts as measured (all decided before any is changed).
        std::vector<std::optional<QuadGrid>> closed(np);
        for (std::size_t i = 0; i < np; ++i) {
            if (isCancelled(progress)) return cancelledResult();
            reportProgress(progress, 0.1 + 0.1 * double(i) / double(np), "merging");
            closed[i] = closeGapsFromSurface(parts, i, inputs[i].pose, params, r.parts[i]);
        }
        for (std::size_t i = 0; i < np; ++i) {
            if (!closed[i]) continue;
            filled[i] = std::move(*closed[i]);
            preparePart(parts[i], filled[i], inputs[i].pose, i, params);
            buildIndex(parts[i]);
        }
    }
    bool cancelled = false;
    const std::vector<long long> votes = findOverlaps(parts, params, progress, cancelled);
    if (cancelled) return cancelledResult();
    const std::vector<bool> flip = orientParts(np, votes);

    // Kept triangles and their vertices.
    reportProgress(progress, 0.8, "merging");
    for (std::size_t i = 0; i < np; ++i) {
        const Part& p = parts[i];
        MergePartStats& s = r.parts[i];
        s.gridTriangles = p.tris.size();
        s.flipped = flip[i];
        std::vector<std::uint32_t> remap(p.world.size(), kNone);
        for (std::size_t k = 0; k < p.world.size(); ++k) {
            if (!p.used[k]) continue;
            ++s.knots;
            s.overlapKnots += p.overlap[k];
            s.duplicatesRemoved += p.keep[k] == 0;
        }
        s.overlapFraction = s.knots ? double(s.overlapKnots) / double(s.knots) : 0.0;
        for (const Tri& t : p.tris) {
            if (!p.keep[t[0]] || !p.keep[t[1]] || !p.keep[t[2]]) continue;
            Tri out{};
            for (int c = 0; c < 3; ++c) {
                const std::uint32_t k = t[std::size_t(c)];
                if (remap[k] == kNone) {
                    if (r.mesh.vertices.size() >= std::size_t(kNone))
                        throw InvalidArgument("mergeMeshes: more than 2^32 - 1 vertices");
                    remap[k] = std::uint32_t(r.mesh.vertices.size());
                    r.mesh.vertices.push_back(p.world[k]);
                    r.part.push_back(std::uint32_t(i));
                    r.knot.push_back(k);
                    r.weight.push_back(p.grid->weights()[k]);
                    r.synthetic.push_back(p.grid->gapIds()[k] >= 0 ? 1 : 0);
                }
                out[std::size_t(c)] = remap[k];
            }
            if (flip[i]) std::swap(out[1], out[2]);
            r.mesh.faces.push_back(out);
            ++s.keptTriangles;
        }
    }
    if (isCancelled(progress)) return cancelledResult();
    reportProgress(progress, 0.9, "merging");
    if (np > 1 && !r.mesh.faces.empty()) r.seamTriangles = stitchSeams(r, np, params, r.seams);
    const MeshBoundary b = meshBoundary(r.mesh.faces, r.mesh.vertices.size());
    r.boundaryEdges = b.boundaryEdges;
    r.holes = b.holes;
    reportProgress(progress, 1.0, "merging");
    return r;
}

}  // namespace qs
