#include "core/mesh/MeshBoundary.h"

#include "core/common/Error.h"

#include <algorithm>
#include <numeric>
#include <string>
#include <utility>

namespace qs {

namespace {
std::uint32_t findRoot(std::vector<std::uint32_t>& parent, std::uint32_t v) {
    while (parent[v] != v) {
        parent[v] = parent[parent[v]];
        v = parent[v];
    }
    return v;
}
}  // namespace

MeshBoundary meshBoundary(const std::vector<std::array<std::uint32_t, 3>>& faces, std::size_t vertexCount) {
    MeshBoundary b;
    // Outgoing directed edges per vertex (CSR); an edge u -> v is on the border when neither another
    // u -> v nor any v -> u exists. Vertex degrees are small, so the lookups are short scans (no sort).
    std::vector<std::uint32_t> parent(vertexCount);
    std::iota(parent.begin(), parent.end(), 0u);
    std::vector<std::uint8_t> used(vertexCount, 0);
    std::vector<std::uint32_t> start(vertexCount + 1, 0);
    for (std::size_t f = 0; f < faces.size(); ++f)
        for (int k = 0; k < 3; ++k) {
            const std::uint32_t u = faces[f][std::size_t(k)], v = faces[f][std::size_t((k + 1) % 3)];
            if (u >= vertexCount || v >= vertexCount)
                throw InvalidArgument("meshBoundary: triangle " + std::to_string(f) + " uses vertex " +
                                      std::to_string(std::max(u, v)) + ", there are " + std::to_string(vertexCount));
            ++start[u + 1];
            used[u] = 1;
            const std::uint32_t ru = findRoot(parent, u), rv = findRoot(parent, v);
            if (ru != rv) parent[ru] = rv;
        }
    for (std::size_t v = 0; v < vertexCount; ++v) start[v + 1] += start[v];
    std::vector<std::uint32_t> target(start[vertexCount]);
    {
        std::vector<std::uint32_t> fill(start.begin(), start.end() - 1);
        for (const auto& t : faces)
            for (int k = 0; k < 3; ++k) target[fill[t[std::size_t(k)]]++] = t[std::size_t((k + 1) % 3)];
    }
    auto count = [&](std::uint32_t u, std::uint32_t v) {
        std::size_t n = 0;
        for (std::uint32_t e = start[u]; e < start[u + 1]; ++e) n += target[e] == v;
        return n;
    };
    std::vector<std::pair<std::uint32_t, std::uint32_t>> half;  // (from, to), ordered by from
    for (std::uint32_t u = 0; u < vertexCount; ++u)
        for (std::uint32_t e = start[u]; e < start[u + 1]; ++e) {
            const std::uint32_t v = target[e];
            const std::size_t same = count(u, v), twin = count(v, u);
            if (same == 1 && twin == 0) {
                half.emplace_back(u, v);
            } else if (same + twin > 2 && (u < v || twin == 0)) {
                // Count the undirected edge once: at its first u -> v use (from the smaller vertex
                // when both directions exist).
                bool first = true;
                for (std::uint32_t e2 = start[u]; e2 < e; ++e2) first = first && target[e2] != v;
                b.nonManifoldEdges += first;
            }
        }
    b.boundaryEdges = half.size();
    std::vector<std::uint8_t> taken(half.size(), 0);
    auto firstOut = [&](std::uint32_t v) {
        return std::size_t(std::lower_bound(half.begin(), half.end(), std::make_pair(v, std::uint32_t(0))) - half.begin());
    };
    for (std::size_t s = 0; s < half.size(); ++s) {
        if (taken[s]) continue;
        std::vector<std::uint32_t> loop;
        std::size_t e = s;
        while (true) {
            taken[e] = 1;
            loop.push_back(half[e].first);
            const std::uint32_t v = half[e].second;
            std::size_t next = half.size();
            for (std::size_t k = firstOut(v); k < half.size() && half[k].first == v; ++k)
                if (!taken[k]) {
                    next = k;
                    break;
                }
            if (next == half.size()) break;  // back at the start (or an open chain at a non-manifold spot)
            e = next;
        }
        b.loops.push_back(std::move(loop));
    }
    // Components and holes: every component keeps its longest loop as the outer border.
    std::vector<std::size_t> componentOf(vertexCount, 0), longest;
    std::vector<std::size_t> loopsPer;
    std::vector<std::int64_t> index(vertexCount, -1);
    for (std::uint32_t v = 0; v < vertexCount; ++v) {
        if (!used[v]) continue;
        const std::uint32_t r = findRoot(parent, v);
        if (index[r] < 0) {
            index[r] = std::int64_t(b.components++);
            loopsPer.push_back(0);
        }
        componentOf[v] = std::size_t(index[r]);
    }
    for (const auto& loop : b.loops) ++loopsPer[componentOf[loop.front()]];
    for (std::size_t n : loopsPer) b.holes += n > 0 ? n - 1 : 0;
    return b;
}

}  // namespace qs
