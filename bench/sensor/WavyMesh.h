#pragma once
/// \file WavyMesh.h
/// The benchmarks' test object: a wavy height field of about `triangles` triangles over
/// 200 x 200 mm, 20 mm high on average (bench_sensor and sensor_profile_probe).

#include "core/scene/MeshShape.h"

#include <cmath>
#include <cstdint>
#include <memory>

namespace qs::bench {

inline std::shared_ptr<const MeshShape> wavyMesh(int triangles) {
    const int n = int(std::sqrt(triangles / 2.0));
    TriangleMesh m;
    m.vertices.reserve(std::size_t(n + 1) * (n + 1));
    for (int j = 0; j <= n; ++j)
        for (int i = 0; i <= n; ++i) {
            const double x = -100 + 200.0 * i / n, y = -100 + 200.0 * j / n;
            m.vertices.emplace_back(float(x), float(y), float(20 + 8 * std::sin(x / 13) * std::cos(y / 17)));
        }
    for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
            const std::uint32_t a = j * (n + 1) + i, b = a + 1, c = a + n + 1, d = c + 1;
            m.faces.push_back({a, b, d});
            m.faces.push_back({a, d, c});
        }
    return std::make_shared<MeshShape>(std::move(m));
}

}  // namespace qs::bench
