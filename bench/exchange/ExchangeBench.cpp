// Exchange readers and the IGES writer on in-memory files: binary STL (200 k triangles, welding),
// XYZ (250 k points, text parsing), OBJ (250 k vertices + 500 k triangles), IGES of a 160 x 160 net.

#include "core/io/IgesWriter.h"
#include "core/io/ObjReader.h"
#include "core/io/StlReader.h"
#include "core/io/XyzReader.h"
#include "core/nurbs/KnotVector.h"

#include <benchmark/benchmark.h>

#include <cmath>
#include <cstring>
#include <sstream>

namespace {

constexpr int kN = 500;  // 500 x 500 vertex grid: 250 k points, 2 * 499^2 triangles

Eigen::Vector3f vertex(int r, int c) { return {float(c), float(r), float(std::sin(0.05 * c) * std::cos(0.03 * r))}; }

std::string binaryStl(int n) {
    std::string s(80, ' ');
    const std::uint32_t count = std::uint32_t(2 * (n - 1) * (n - 1));
    s.append(reinterpret_cast<const char*>(&count), 4);
    auto corner = [&](int r, int c) { const Eigen::Vector3f v = vertex(r, c); s.append(reinterpret_cast<const char*>(v.data()), 12); };
    for (int r = 0; r + 1 < n; ++r)
        for (int c = 0; c + 1 < n; ++c)
            for (int t = 0; t < 2; ++t) {
                s.append(12, '\0');
                corner(r, c);
                if (t == 0) corner(r, c + 1), corner(r + 1, c + 1);
                else corner(r + 1, c + 1), corner(r + 1, c);
                s.append(2, '\0');
            }
    return s;
}

std::string xyz(int n) {
    std::ostringstream o;
    o.precision(7);
    for (int r = 0; r < n; ++r)
        for (int c = 0; c < n; ++c) {
            const Eigen::Vector3f v = vertex(r, c);
            o << v.x() << ' ' << v.y() << ' ' << v.z() << '\n';
        }
    return o.str();
}

std::string obj(int n) {
    std::ostringstream o;
    o.precision(7);
    for (int r = 0; r < n; ++r)
        for (int c = 0; c < n; ++c) {
            const Eigen::Vector3f v = vertex(r, c);
            o << "v " << v.x() << ' ' << v.y() << ' ' << v.z() << '\n';
        }
    for (int r = 0; r + 1 < n; ++r)
        for (int c = 0; c + 1 < n; ++c) {
            const int a = r * n + c + 1;
            o << "f " << a << ' ' << a + 1 << ' ' << a + n + 1 << ' ' << a + n << '\n';
        }
    return o.str();
}

void BM_ReadBinaryStl(benchmark::State& st) {
    const std::string b = binaryStl(kN);
    for (auto _ : st) benchmark::DoNotOptimize(qs::parseStl(b, "bench.stl").pointCount());
    st.counters["triangles"] = double(2 * (kN - 1) * (kN - 1));
    st.SetBytesProcessed(std::int64_t(st.iterations()) * std::int64_t(b.size()));
}
BENCHMARK(BM_ReadBinaryStl)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime();

void BM_ReadXyz(benchmark::State& st) {
    const std::string b = xyz(kN);
    for (auto _ : st) benchmark::DoNotOptimize(qs::parseXyz(b, "bench.xyz").pointCount());
    st.SetBytesProcessed(std::int64_t(st.iterations()) * std::int64_t(b.size()));
}
BENCHMARK(BM_ReadXyz)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime();

void BM_ReadObj(benchmark::State& st) {
    const std::string b = obj(kN);
    for (auto _ : st) benchmark::DoNotOptimize(qs::parseObj(b, "bench.obj").triangles.size());
    st.SetBytesProcessed(std::int64_t(st.iterations()) * std::int64_t(b.size()));
}
BENCHMARK(BM_ReadObj)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime();

void BM_WriteIges(benchmark::State& st) {
    const int n = 160;
    std::vector<Eigen::Vector3d> poles;
    for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) poles.emplace_back(i, j, std::sin(0.1 * i) * std::cos(0.1 * j));
    const qs::NurbsSurface s(qs::KnotVector::clampedUniform(3, n), qs::KnotVector::clampedUniform(3, n), poles);
    qs::IgesWriteParams p;
    p.timestamp = "20261214.000000";
    for (auto _ : st) benchmark::DoNotOptimize(qs::formatIges({s}, p).size());
    st.counters["poles"] = double(n * n);
}
BENCHMARK(BM_WriteIges)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime();

}  // namespace

BENCHMARK_MAIN();
