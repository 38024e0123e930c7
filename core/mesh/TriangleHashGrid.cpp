#include "core/mesh/TriangleHashGrid.h"

#include "core/common/Error.h"
#include "core/common/Format.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

namespace qs {

namespace {
constexpr std::int64_t kCellLimit = std::int64_t(1) << 20;
}  // namespace

std::uint64_t TriangleHashGrid::key(std::int64_t x, std::int64_t y, std::int64_t z) const noexcept {
    return (std::uint64_t(x + kCellLimit) << 42) | (std::uint64_t(y + kCellLimit) << 21) | std::uint64_t(z + kCellLimit);
}

TriangleHashGrid::TriangleHashGrid(const std::vector<Eigen::Vector3f>& vertices,
                                   const std::vector<std::array<std::uint32_t, 3>>& faces, double cellMm)
    : m_vertices(&vertices), m_faces(&faces), m_cellMm(cellMm) {
    if (!(cellMm > 0.0) || !std::isfinite(cellMm))
        throw InvalidArgument("TriangleHashGrid: cell size must be > 0 mm, got " + formatNumber(cellMm, 6));
    const double inv = 1.0 / cellMm;
    auto cellOf = [&](double v, std::size_t face) {
        const double c = std::floor(v * inv);
        if (!(std::abs(c) < double(kCellLimit)))
            throw InvalidArgument("TriangleHashGrid: face " + std::to_string(face) + " has coordinate " + formatNumber(v, 9) +
                                  " mm, beyond 2^20 cells of " + formatNumber(cellMm, 6) + " mm");
        return std::int64_t(c);
    };
    std::vector<std::pair<std::uint64_t, std::uint32_t>> pairs;
    pairs.reserve(faces.size() * 2);
    for (std::size_t f = 0; f < faces.size(); ++f) {
        Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
        Eigen::Vector3d hi = -lo;
        for (std::uint32_t v : faces[f]) {
            if (v >= vertices.size())
                throw InvalidArgument("TriangleHashGrid: face " + std::to_string(f) + " uses vertex " + std::to_string(v) +
                                      ", there are " + std::to_string(vertices.size()));
            const Eigen::Vector3d p = vertices[v].cast<double>();
            if (!p.allFinite())
                throw InvalidArgument("TriangleHashGrid: face " + std::to_string(f) + " uses non-finite vertex " +
                                      std::to_string(v));
            lo = lo.cwiseMin(p);
            hi = hi.cwiseMax(p);
        }
        const std::int64_t x0 = cellOf(lo.x(), f), x1 = cellOf(hi.x(), f);
        const std::int64_t y0 = cellOf(lo.y(), f), y1 = cellOf(hi.y(), f);
        const std::int64_t z0 = cellOf(lo.z(), f), z1 = cellOf(hi.z(), f);
        for (std::int64_t x = x0; x <= x1; ++x)
            for (std::int64_t y = y0; y <= y1; ++y)
                for (std::int64_t z = z0; z <= z1; ++z) pairs.emplace_back(key(x, y, z), std::uint32_t(f));
    }
    std::sort(pairs.begin(), pairs.end());
    m_entries.resize(pairs.size());
    m_cells.reserve(pairs.size() / 2 + 1);
    std::size_t i = 0;
    while (i < pairs.size()) {
        std::size_t j = i;
        while (j < pairs.size() && pairs[j].first == pairs[i].first) {
            m_entries[j] = pairs[j].second;
            ++j;
        }
        m_cells.emplace(pairs[i].first, std::make_pair(std::uint32_t(i), std::uint32_t(j)));
        i = j;
    }
}

TriangleHashGrid::Hit TriangleHashGrid::closest(const Eigen::Vector3d& p, double maxDistanceMm) const {
    Hit best;
    if (!m_faces || m_faces->empty() || !p.allFinite() || !(maxDistanceMm >= 0.0)) return best;
    const double inv = 1.0 / m_cellMm;
    std::int64_t lo[3], hi[3];
    for (int a = 0; a < 3; ++a) {
        const double l = std::floor((p[a] - maxDistanceMm) * inv), h = std::floor((p[a] + maxDistanceMm) * inv);
        if (h < -double(kCellLimit) || l >= double(kCellLimit)) return best;
        lo[a] = std::int64_t(std::max(l, -double(kCellLimit)));
        hi[a] = std::int64_t(std::min(h, double(kCellLimit - 1)));
    }
    double bestD2 = maxDistanceMm * maxDistanceMm;
    const auto& verts = *m_vertices;
    const auto& faces = *m_faces;
    auto scanCell = [&](std::int64_t x, std::int64_t y, std::int64_t z) {
        const auto it = m_cells.find(key(x, y, z));
        if (it == m_cells.end()) return;
        for (std::uint32_t e = it->second.first; e < it->second.second; ++e) {
            const std::uint32_t f = m_entries[e];
            const auto& t = faces[f];
            Eigen::Vector3d bary;
            const Eigen::Vector3d q = closestPointOnTriangle(p, verts[t[0]].cast<double>(), verts[t[1]].cast<double>(),
                                                             verts[t[2]].cast<double>(), bary);
            const double d2 = (q - p).squaredNorm();
            if (d2 <= bestD2 && (!best.found || d2 < best.distanceMm * best.distanceMm)) {
                bestD2 = d2;
                best.found = true;
                best.face = f;
                best.point = q;
                best.barycentric = bary;
                best.distanceMm = std::sqrt(d2);
            }
        }
    };
    // The cell holding p first: on a surface its closest triangle is usually there, and the other
    // cells are then visited only when their box comes closer than that.
    std::int64_t home[3];
    for (int a = 0; a < 3; ++a) home[a] = std::int64_t(std::floor(p[a] * inv));
    const bool homeInRange = home[0] >= lo[0] && home[0] <= hi[0] && home[1] >= lo[1] && home[1] <= hi[1] &&
                             home[2] >= lo[2] && home[2] <= hi[2];
    if (homeInRange) scanCell(home[0], home[1], home[2]);
    for (std::int64_t x = lo[0]; x <= hi[0]; ++x)
        for (std::int64_t y = lo[1]; y <= hi[1]; ++y)
            for (std::int64_t z = lo[2]; z <= hi[2]; ++z) {
                if (homeInRange && x == home[0] && y == home[1] && z == home[2]) continue;
                const std::int64_t c[3] = {x, y, z};
                double d2 = 0.0;
                for (int a = 0; a < 3; ++a) {
                    const double cellLo = double(c[a]) * m_cellMm, cellHi = cellLo + m_cellMm;
                    const double d = std::max({0.0, cellLo - p[a], p[a] - cellHi});
                    d2 += d * d;
                }
                if (d2 > bestD2) continue;
                scanCell(x, y, z);
            }
    return best;
}

Eigen::Vector3d closestPointOnTriangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                       const Eigen::Vector3d& c, Eigen::Vector3d& bary) {
    // Ericson 2005, 5.1.5: Voronoi regions of the vertices, edges and face.
    const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
    const double d1 = ab.dot(ap), d2 = ac.dot(ap);
    if (d1 <= 0.0 && d2 <= 0.0) {
        bary = {1.0, 0.0, 0.0};
        return a;
    }
    const Eigen::Vector3d bp = p - b;
    const double d3 = ab.dot(bp), d4 = ac.dot(bp);
    if (d3 >= 0.0 && d4 <= d3) {
        bary = {0.0, 1.0, 0.0};
        return b;
    }
    const double vc = d1 * d4 - d3 * d2;
    if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) {
        const double v = d1 / (d1 - d3);
        bary = {1.0 - v, v, 0.0};
        return a + v * ab;
    }
    const Eigen::Vector3d cp = p - c;
    const double d5 = ab.dot(cp), d6 = ac.dot(cp);
    if (d6 >= 0.0 && d5 <= d6) {
        bary = {0.0, 0.0, 1.0};
        return c;
    }
    const double vb = d5 * d2 - d1 * d6;
    if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) {
        const double w = d2 / (d2 - d6);
        bary = {1.0 - w, 0.0, w};
        return a + w * ac;
    }
    const double va = d3 * d6 - d5 * d4;
    if (va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0) {
        const double w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        bary = {0.0, 1.0 - w, w};
        return b + w * (c - b);
    }
    const double sum = va + vb + vc;
    if (!(sum > 0.0)) {  // degenerate triangle: nearest vertex
        const double da = ap.squaredNorm(), db = bp.squaredNorm(), dc = cp.squaredNorm();
        if (da <= db && da <= dc) {
            bary = {1.0, 0.0, 0.0};
            return a;
        }
        if (db <= dc) {
            bary = {0.0, 1.0, 0.0};
            return b;
        }
        bary = {0.0, 0.0, 1.0};
        return c;
    }
    const double denom = 1.0 / sum;
    const double v = vb * denom, w = vc * denom;
    bary = {1.0 - v - w, v, w};
    return a + ab * v + ac * w;
}

}  // namespace qs
