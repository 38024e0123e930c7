#include "core/preprocess/ScanlinePreprocess.h"

#include "core/preprocess/LineResampling.h"
#include "core/preprocess/LineSmoothing.h"
#include "core/preprocess/LineWeights.h"
#include "core/preprocess/PreprocessSimd.h"

#include "core/common/Error.h"
#include "core/common/Format.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string>

#ifdef QS_HAVE_FMA_PATH  // PreprocessCommon.h
#include <immintrin.h>
#endif

namespace qs {

using pre::computeWeights;
using pre::FitBuffers;
using pre::fitRun;
using pre::kDeg;
using pre::Run;
using pre::Vec3;
using pre::WeightBuffers;
using pre::require;
using pre::RunFit;
using pre::sampleRun;
using pre::smooth;
using pre::SmoothBuffers;

namespace pre {

/// kthBits (PreprocessCommon.h): a radix select. Per round the 8 bits below the candidates'
/// common prefix are a digit, a histogram of it names the digit of the k-th, and the candidates
/// with that digit are kept: each round fixes at least 8 more bits; at 16 candidates or fewer
/// std::nth_element finishes. No branch per value, where std::nth_element's
/// partitions branch on every comparison (unpredictably on these values).
std::uint64_t kthBits(std::uint64_t* u, std::size_t n, std::size_t k) {
    std::uint64_t orB = 0, andB = ~std::uint64_t(0);
    for (std::size_t i = 0; i < n; ++i) {
        orB |= u[i];
        andB &= u[i];
    }
    for (;;) {
        const std::uint64_t diff = orB ^ andB;
        if (diff == 0) return u[0];  // all candidates equal
        if (n <= 16) {  // a few left: the same value by the plain selection
            std::nth_element(u, u + k, u + n);
            return u[k];
        }
        const int h = 63 - __builtin_clzll(diff);
        const int shift = h >= 7 ? h - 7 : 0;
        // two histograms (even and odd i): consecutive values of one digit do not chain
        // through one counter
        std::uint32_t hist[2][256] = {};
        std::size_t i = 0;
        for (; i + 2 <= n; i += 2) {
            ++hist[0][(u[i] >> shift) & 255];
            ++hist[1][(u[i + 1] >> shift) & 255];
        }
        if (i < n) ++hist[0][(u[i] >> shift) & 255];
        std::size_t d = 0, below = 0;
        while (below + hist[0][d] + hist[1][d] <= k) below += hist[0][d] + hist[1][d], ++d;
        k -= below;
        std::size_t c = 0;  // keep the candidates with digit d, in place, branch-free
        for (i = 0; i < n; ++i) {
            const std::uint64_t v = u[i];
            u[c] = v;
            c += ((v >> shift) & 255) == d;
        }
        n = c;
        orB = 0;
        andB = ~std::uint64_t(0);
        for (i = 0; i < n; ++i) {
            orB |= u[i];
            andB &= u[i];
        }
    }
}

}  // namespace pre

namespace {

/// Whether all n packed xyz points are finite (|v| <= FLT_MAX: false for NaN and inf, like
/// std::isfinite), without a branch per point (vectorised).
QS_SIMD_CLONES bool allFinite(std::size_t n, const float* xyz) {
    const float big = std::numeric_limits<float>::max();
    const std::size_t c = 3 * n;
    unsigned bad = 0;  // per 3 * 256 coordinates, so that it cannot overflow
    for (std::size_t k0 = 0; k0 < c && bad == 0; k0 += 768) {
        const std::size_t k1 = std::min(c, k0 + 768);
        for (std::size_t k = k0; k < k1; ++k) bad += std::fabs(xyz[k]) <= big ? 0u : 1u;
    }
    return bad == 0;
}

/// out[k] = double(xyz[k]) for the 3n coordinates, src[i] = i (the NaN filter when nothing is
/// dropped: the same values as the point-by-point cast).
QS_SIMD_CLONES void widenAll(std::size_t n, const float* __restrict xyz, double* __restrict out,
                             std::size_t* __restrict src) {
    for (std::size_t k = 0; k < 3 * n; ++k) out[k] = double(xyz[k]);
    for (std::size_t i = 0; i < n; ++i) src[i] = i;
}

#ifdef QS_HAVE_FMA_PATH
/// The NaN filter's usual case and the squared segments in one AVX2 pass over the n packed float
/// points: out[k] = double(xyz[k]), src[i] = i, seg2[i] = |p[i+1] - p[i]|^2 ((dx^2 + dy^2) + dz^2
/// of the widened points, no contraction: the values of widenAll and segmentLengthsAvx2<false>),
/// 4 points at a time (widened, stored, transposed in registers; a block's segments formed when the
/// next block is at hand). Returns whether every point is finite (|v| <= FLT_MAX, as allFinite);
/// if not, out, src and seg2 are to be redone by the point-by-point filter.
__attribute__((noinline, target("avx2,fma"))) bool widenSegmentsAvx2(std::size_t n, const float* xyz, double* out,
                                                                    std::size_t* src, double* seg2) {
    const __m128i absMask = _mm_set1_epi32(0x7fffffff);
    __m128i top = _mm_setzero_si128();
    __m256i idx = _mm256_setr_epi64x(0, 1, 2, 3);
    const __m256i four = _mm256_set1_epi64x(4);
    static_assert(sizeof(std::size_t) == 8, "64-bit indices");
    std::size_t i = 0;
    __m256d px = _mm256_setzero_pd(), py = px, pz = px;  // the block before, transposed
    for (; i + 4 <= n; i += 4) {
        const float* q = xyz + 3 * i;
        const __m128 f0 = _mm_loadu_ps(q), f1 = _mm_loadu_ps(q + 4), f2 = _mm_loadu_ps(q + 8);
        // |v| as bits: finite iff <= the bits of FLT_MAX (inf and NaN patterns lie above), so the
        // largest of them, unsigned, decides once after the loop.
        top = _mm_max_epu32(top, _mm_max_epu32(_mm_max_epu32(_mm_and_si128(_mm_castps_si128(f0), absMask),
                                                             _mm_and_si128(_mm_castps_si128(f1), absMask)),
                                               _mm_and_si128(_mm_castps_si128(f2), absMask)));
        const __m256d l0 = _mm256_cvtps_pd(f0), l1 = _mm256_cvtps_pd(f1), l2 = _mm256_cvtps_pd(f2);
        double* o = out + 3 * i;
        _mm256_storeu_pd(o, l0);
        _mm256_storeu_pd(o + 4, l1);
        _mm256_storeu_pd(o + 8, l2);
        _mm256_storeu_si256(reinterpret_cast<__m256i*>(src + i), idx);
        idx = _mm256_add_epi64(idx, four);
        const __m256d a = _mm256_permute2f128_pd(l0, l1, 0x30);  // x0 y0 | x2 y2
        const __m256d b = _mm256_permute2f128_pd(l1, l2, 0x30);  // y1 z1 | y3 z3
        const __m256d c = _mm256_permute2f128_pd(l0, l2, 0x21);  // z0 x1 | z2 x3
        const __m256d x = _mm256_blend_pd(a, c, 0xA), y = _mm256_shuffle_pd(a, b, 0x5), z = _mm256_blend_pd(c, b, 0xA);
        if (i >= 4) {  // the segments i - 4 .. i - 1
            const __m256d dx = _mm256_sub_pd(pre::shiftIn(px, x), px), dy = _mm256_sub_pd(pre::shiftIn(py, y), py),
                          dz = _mm256_sub_pd(pre::shiftIn(pz, z), pz);
            _mm256_storeu_pd(seg2 + i - 4, _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(dx, dx), _mm256_mul_pd(dy, dy)),
                                                         _mm256_mul_pd(dz, dz)));
        }
        px = x;
        py = y;
        pz = z;
    }
    const float fmax = std::numeric_limits<float>::max();
    std::uint32_t fmaxBits;
    std::memcpy(&fmaxBits, &fmax, sizeof fmaxBits);
    // top <= fmaxBits in every lane: max(top, fmaxBits) == fmaxBits
    bool fin = _mm_movemask_epi8(_mm_cmpeq_epi32(_mm_max_epu32(top, _mm_set1_epi32(int(fmaxBits))),
                                                 _mm_set1_epi32(int(fmaxBits)))) == 0xFFFF;
    for (std::size_t k = 3 * i; k < 3 * n; ++k) {
        out[k] = double(xyz[k]);
        fin = fin && std::fabs(xyz[k]) <= fmax;
    }
    for (std::size_t j = i; j < n; ++j) src[j] = j;
    for (std::size_t j = i >= 4 ? i - 4 : 0; j + 1 < n; ++j) {
        const double dx = out[3 * j + 3] - out[3 * j], dy = out[3 * j + 4] - out[3 * j + 1],
                     dz = out[3 * j + 5] - out[3 * j + 2];
        seg2[j] = (dx * dx + dy * dy) + dz * dz;
    }
    return fin;
}
#endif

/// The first k < n with seg2[k] > spike2 and seg2[k + 1] > spike2 (a spike candidate: point k + 1
/// of the segments seg2[k], seg2[k + 1]), or n; in blocks of 64 with a vectorised count, so
/// that the usual line (no candidate) costs no branch per point.
QS_SIMD_CLONES std::size_t spikeCandidate(std::size_t n, const double* seg2, double spike2) {
    std::size_t k0 = 0;
    for (; k0 + 64 <= n; k0 += 64) {
        unsigned c = 0;
        for (std::size_t k = k0; k < k0 + 64; ++k) c += (seg2[k] > spike2) & (seg2[k + 1] > spike2) ? 1u : 0u;
        if (c != 0) break;
    }
    for (std::size_t k = k0; k < n; ++k)
        if (seg2[k] > spike2 && seg2[k + 1] > spike2) return k;
    return n;
}

/// The first k < n with seg2[k] > gap2, or n; in blocks of 64 with a vectorised count (as
/// spikeCandidate).
QS_SIMD_CLONES std::size_t firstAbove(std::size_t n, const double* seg2, double gap2) {
    std::size_t k0 = 0;
    for (; k0 + 64 <= n; k0 += 64) {
        unsigned c = 0;
        for (std::size_t k = k0; k < k0 + 64; ++k) c += seg2[k] > gap2 ? 1u : 0u;
        if (c != 0) break;
    }
    for (std::size_t k = k0; k < n; ++k)
        if (seg2[k] > gap2) return k;
    return n;
}

/// Runs [begin, end) of the n points split where consecutive points are farther apart than gap;
/// seg2[i] = |p[i+1] - p[i]|^2 (n - 1 values). The splits found by firstAbove (usually none).
void splitRuns(const std::vector<double>& seg2, std::size_t n, double gap, std::vector<Run>& runs) {
    runs.clear();
    const double gap2 = gap * gap;
    const std::size_t segs = n > 0 ? n - 1 : 0;
    std::size_t b = 0;
    for (std::size_t k = 0; k < segs; ++k) {
        k += firstAbove(segs - k, seg2.data() + k, gap2);
        if (k >= segs) break;
        runs.emplace_back(b, k + 1);  // split between points k and k + 1
        b = k + 1;
    }
    if (n > b) runs.emplace_back(b, n);
}

/// seg2[i] = |p[i+1] - p[i]|^2 for the n segments of the packed xyz points, (dx^2 + dy^2) + dz^2
/// as Eigen's squaredNorm, element-wise (vectorised in the clones).
QS_SIMD_CLONES void segmentSquares(std::size_t n, const double* __restrict xyz, double* __restrict seg2) {
    for (std::size_t i = 0; i < n; ++i) {
        const double dx = xyz[3 * i + 3] - xyz[3 * i], dy = xyz[3 * i + 4] - xyz[3 * i + 1],
                     dz = xyz[3 * i + 5] - xyz[3 * i + 2];
        seg2[i] = (dx * dx + dy * dy) + dz * dz;
    }
}

/// out[k] = float(xyz[k]) for the 3n coordinates of n packed points (the cast of each point).
QS_SIMD_CLONES void narrowAll(std::size_t n, const double* __restrict xyz, float* __restrict out) {
    for (std::size_t k = 0; k < 3 * n; ++k) out[k] = float(xyz[k]);
}

}  // namespace

void validatePreprocessParams(const PreprocessParams& p) {
    const auto& w = p.weights;
    require(w.baselinePoints >= 1, "weights.baselinePoints must be >= 1, got " + std::to_string(w.baselinePoints));
    require(w.viewExponent >= 0 && w.laserExponent >= 0 && w.qualityExponent >= 0,
            "weights exponents must be >= 0, got view " + formatNumber(w.viewExponent, 6) + ", laser " +
                formatNumber(w.laserExponent, 6) + ", quality " + formatNumber(w.qualityExponent, 6));
    require(w.edgeMinDeg >= 0 && w.edgeMinDeg < w.edgeFullDeg && w.edgeFullDeg <= 180,
            "weights need 0 <= edgeMinDeg < edgeFullDeg <= 180, got " + formatNumber(w.edgeMinDeg, 6) + ", " +
                formatNumber(w.edgeFullDeg, 6));
    require(w.neighbourWindow >= 0, "weights.neighbourWindow must be >= 0, got " + std::to_string(w.neighbourWindow));
    if (w.cameraDirection) require(w.cameraDirection->allFinite() && w.cameraDirection->norm() > 0, "weights.cameraDirection must be a non-zero finite vector");
    if (w.cameraPositionMm) require(w.cameraPositionMm->allFinite(), "weights.cameraPositionMm must be finite");
    const auto& o = p.outliers;
    require(o.gapMm >= 0 && o.gapFactor > 0, "outliers need gapMm >= 0 and gapFactor > 0, got " + formatNumber(o.gapMm, 6) +
                                                 ", " + formatNumber(o.gapFactor, 6));
    require(o.minRunPoints >= 1, "outliers.minRunPoints must be >= 1, got " + std::to_string(o.minRunPoints));
    require(o.spikeMm >= 0 && o.spikeFactor > 0, "outliers need spikeMm >= 0 and spikeFactor > 0, got " +
                                                     formatNumber(o.spikeMm, 6) + ", " + formatNumber(o.spikeFactor, 6));
    const auto& s = p.smoothing;
    require(s.toleranceMm > 0 && std::isfinite(s.toleranceMm), "smoothing.toleranceMm must be > 0, got " + formatNumber(s.toleranceMm, 6));
    require(s.rangeSigmaMm >= 0 && std::isfinite(s.rangeSigmaMm), "smoothing.rangeSigmaMm must be >= 0, got " + formatNumber(s.rangeSigmaMm, 6));
    require(s.radiusPoints >= 1 && s.iterations >= 1, "smoothing needs radiusPoints >= 1 and iterations >= 1, got " +
                                                          std::to_string(s.radiusPoints) + ", " + std::to_string(s.iterations));
    const auto& r = p.resample;
    require(r.maxDeviationMm > 0 && std::isfinite(r.maxDeviationMm), "resample.maxDeviationMm must be > 0, got " + formatNumber(r.maxDeviationMm, 6));
    require(r.spacing >= 0 && std::isfinite(r.spacing), "resample.spacing must be >= 0, got " + formatNumber(r.spacing, 6));
    require(r.initialSpans >= 1 && r.maxRounds >= 1, "resample needs initialSpans >= 1 and maxRounds >= 1, got " +
                                                         std::to_string(r.initialSpans) + ", " + std::to_string(r.maxRounds));
}

bool anyPreprocessStep(const PreprocessParams& p) noexcept {
    return p.weights.enabled || p.outliers.enabled || p.smoothing.enabled || p.resample.enabled;
}

struct ScanlinePreprocessor::Workspace {
    std::vector<Vec3> p;
    std::vector<std::size_t> src, cells;
    std::vector<float> w, outW;
    std::vector<double> seg2;
    std::vector<std::uint64_t> spacing;  // the median's samples as bits (pre::kthBits)
    std::vector<char> drop;
    std::vector<Run> runs;
    SmoothBuffers smooth;
    WeightBuffers weights;
    FitBuffers fit;
};

ScanlinePreprocessor::ScanlinePreprocessor(const PreprocessParams& params)
    : m_params(params), m_ws(std::make_unique<Workspace>()) {
    validatePreprocessParams(m_params);
}
ScanlinePreprocessor::~ScanlinePreprocessor() = default;
ScanlinePreprocessor::ScanlinePreprocessor(ScanlinePreprocessor&&) noexcept = default;
ScanlinePreprocessor& ScanlinePreprocessor::operator=(ScanlinePreprocessor&&) noexcept = default;

const PreprocessResult& ScanlinePreprocessor::process(const Scanline& line, const Scanline* prev, const Scanline* next) {
    return run(line, prev, next, false);
}

const PreprocessResult& ScanlinePreprocessor::processOrganized(const Scanline& line, const Scanline* prev,
                                                               const Scanline* next) {
    return run(line, prev, next, true);
}

const PreprocessResult& ScanlinePreprocessor::run(const Scanline& line, const Scanline* prev, const Scanline* next,
                                                  bool organized) {
    if (line.hasQuality() && line.quality.size() != line.points.size())
        throw InvalidArgument("preprocess: line " + std::to_string(line.id) + " has " +
                              std::to_string(line.quality.size()) + " quality values for " +
                              std::to_string(line.points.size()) + " points");
    const PreprocessParams& params = m_params;
    Workspace& ws = *m_ws;
    PreprocessResult& res = m_result;
    // Geometry fields of the line; the point buffers keep their capacity.
    res.line.id = line.id;
    res.line.timestampS = line.timestampS;
    res.line.sensorId = line.sensorId;
    res.line.stagePose = line.stagePose;
    res.line.laserOrigin = line.laserOrigin;
    res.line.fanDirection = line.fanDirection;
    res.line.planeNormal = line.planeNormal;
    res.removed.clear();
    res.maxDisplacementMm = 0.0;
    res.maxFitDeviationMm = 0.0;
    res.fitPoles = 0;
    res.fitStop = ResampleStop::NotRun;

    // Finite points with their input indices.
    std::vector<Vec3>& p = ws.p;
    std::vector<std::size_t>& src = ws.src;
    std::vector<float>& w = ws.w;
    // Written in place into buffers sized for every point (no push_back per point).
    p.resize(line.points.size());
    src.resize(line.points.size());
    std::size_t kept = 0;
    static_assert(sizeof(Eigen::Vector3f) == 3 * sizeof(float) && sizeof(Vec3) == 3 * sizeof(double),
                  "packed xyz points");
    const std::size_t nIn = line.points.size();
    std::vector<double>& seg2 = ws.seg2;
    bool haveSeg2 = false;  // seg2 already made with the widening
#ifdef QS_HAVE_FMA_PATH
    if (nIn > 1 && pre::haveAvx2Fma()) {
        seg2.resize(nIn - 1);
        haveSeg2 = widenSegmentsAvx2(nIn, line.points.data()->data(), p.data()->data(), src.data(), seg2.data());
    }
#endif
    if (haveSeg2) {  // the usual case: every point finite and kept
        kept = nIn;
    } else if (nIn > 0 && allFinite(nIn, line.points.data()->data())) {  // the same, plain kernels
        widenAll(nIn, line.points.data()->data(), p.data()->data(), src.data());
        kept = nIn;
    } else {
        for (std::size_t i = 0; i < line.points.size(); ++i) {
            const Eigen::Vector3f& q = line.points[i];
            if (std::isfinite(q.x()) && std::isfinite(q.y()) && std::isfinite(q.z())) {
                p[kept] = q.cast<double>();
                src[kept] = i;
                ++kept;
            } else {
                res.removed.push_back({i, RemovalReason::NotFinite});
            }
        }
    }
    p.resize(kept);
    src.resize(kept);
    // The weights step writes every w (sized here already, so that w does not shrink to 0 and
    // grow again, zero-filled, on every line without quality).
    w.resize(line.hasQuality() || params.weights.enabled ? kept : 0);
    if (line.hasQuality())
        for (std::size_t i = 0; i < w.size(); ++i) w[i] = line.quality[src[i]];
    // Squared segment lengths |p[i+1] - p[i]|^2, shared by the median spacing, the spike test
    // and the run split (each computed them itself before).
    auto segments = [&]() {
        seg2.resize(p.size() > 0 ? p.size() - 1 : 0);
        if (seg2.empty()) return;
#ifdef QS_HAVE_FMA_PATH
        if (pre::haveAvx2Fma()) {
            pre::segmentLengthsAvx2<false>(seg2.size(), p.data()->data(), seg2.data());
            return;
        }
#endif
        segmentSquares(seg2.size(), p.data()->data(), seg2.data());
    };
    if (!haveSeg2) segments();

    double spacing = 0.0;
    if (p.size() >= 2) {
        // Median of at most kMedianSamples evenly spread segments (the exact median of all of
        // them costs more than the rest of the outlier step).
        constexpr std::size_t kMedianSamples = 512;
        const std::size_t segs = p.size() - 1, stride = (segs + kMedianSamples - 1) / kMedianSamples;
        // seg2 holds squared lengths of finite points: non-negative and below NaN, checked anyway
        // (a NaN or negative value falls back to std::nth_element: the same result as before).
        ws.spacing.resize((segs + stride - 1) / stride);
        const std::size_t ns = ws.spacing.size();
        std::uint64_t* u = ws.spacing.data();
        bool ordered = true;
        constexpr std::uint64_t kInfBits = 0x7ff0000000000000ull;
        for (std::size_t j = 0; j < ns; ++j) {
            std::memcpy(&u[j], &seg2[j * stride], sizeof(double));
            ordered &= u[j] <= kInfBits;
        }
        double median;
        if (ordered) {
            const std::uint64_t b = pre::kthBits(u, ns, ns / 2);
            std::memcpy(&median, &b, sizeof median);
        } else {  // not reached from finite points (kept: the same answer as before if it were)
            std::vector<double> v(ns);
            for (std::size_t j = 0; j < ns; ++j) v[j] = seg2[j * stride];
            std::nth_element(v.begin(), v.begin() + std::ptrdiff_t(ns / 2), v.end());
            median = v[ns / 2];
        }
        spacing = std::sqrt(median);
    }
    const double gap = params.outliers.gapMm > 0 ? params.outliers.gapMm
                                                 : (spacing > 0 ? params.outliers.gapFactor * spacing : 1e300);

    auto keepOnly = [&](const std::vector<char>& drop, RemovalReason why) {
        std::size_t o = 0;
        for (std::size_t i = 0; i < p.size(); ++i) {
            if (drop[i]) { res.removed.push_back({src[i], why}); continue; }
            p[o] = p[i]; src[o] = src[i]; if (!w.empty()) w[o] = w[i];
            ++o;
        }
        p.resize(o); src.resize(o); if (!w.empty()) w.resize(o);
    };
    if (params.outliers.enabled && p.size() >= 3) {
        const double spike = params.outliers.spikeMm > 0 ? params.outliers.spikeMm : params.outliers.spikeFactor * spacing;
        const double spike2 = spike * spike;
        ws.drop.assign(p.size(), 0);
        bool any = false;
        // Candidates (both segments longer than the spike distance) are rare: a vectorised scan
        // for them first, the chord test only where one is found.
        for (std::size_t i0 = 1; i0 + 1 < p.size();) {
            const std::size_t i = i0 + spikeCandidate(p.size() - 1 - i0, seg2.data() + i0 - 1, spike2);
            if (i + 1 >= p.size()) break;
            const double dp = seg2[i - 1], dn = seg2[i];  // the same values: (-d)^2 = d^2
            if ((p[i + 1] - p[i - 1]).squaredNorm() < 0.25 * std::min(dp, dn)) {
                ws.drop[i] = 1;
                any = true;
            }
            i0 = i + 1;
        }
        if (any) {
            keepOnly(ws.drop, RemovalReason::Spike);
            segments();
        }
        splitRuns(seg2, p.size(), gap, ws.runs);
        ws.drop.assign(p.size(), 0);
        any = false;
        for (const auto& [b, e] : ws.runs)
            if (e - b < std::size_t(params.outliers.minRunPoints)) {
                for (std::size_t i = b; i < e; ++i) ws.drop[i] = 1;
                any = true;
            }
        if (any) {
            keepOnly(ws.drop, RemovalReason::Isolated);
            segments();
            splitRuns(seg2, p.size(), gap, ws.runs);
        }  // else the runs just found are those of p
        std::sort(res.removed.begin(), res.removed.end(),
                  [](const RemovedPoint& a, const RemovedPoint& b) { return a.index < b.index; });
    } else {
        splitRuns(seg2, p.size(), gap, ws.runs);
    }
    const std::vector<Run>& runs = ws.runs;

    if (params.weights.enabled) computeWeights(line, p, src, runs, params.weights, prev, next, w, ws.weights);
    if (params.smoothing.enabled) {
        // The weights step's float copy of p (made just above, p unchanged since) saves the
        // smoothing its own double -> float pass.
        const float* pf[3] = {ws.weights.ownX, ws.weights.ownY, ws.weights.ownZ};
        const bool haveF = params.weights.enabled && ws.weights.ownCount == p.size();
        res.maxDisplacementMm = smooth(p, runs, params.smoothing, spacing, ws.smooth, haveF ? pf : nullptr);
    }

    const bool haveW = !w.empty();
    std::vector<Eigen::Vector3f>& outPts = res.line.points;
    std::vector<float>& outQ = res.line.quality;
    if (params.resample.enabled) {
        // The samples go straight into the output line as floats (sampleRun rounds each
        // coordinate: the values the narrowing of double samples gave); below, line's points are
        // not read (sampleRun reads its pose fields only; the sizes are nIn).
        std::vector<Eigen::Vector3f>& outP = outPts;
        std::vector<float>& outW = ws.outW;
        outP.clear();
        outW.clear();
        if (organized) {  // every cell keeps its place; runs are re-distributed over their cells
            outP.assign(nIn, Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN()));
            if (haveW) outW.assign(nIn, 0.0f);
            for (std::size_t i = 0; i < p.size(); ++i) {
                outP[src[i]] = p[i].cast<float>();
                if (haveW) outW[src[i]] = w[i];
            }
        }
        res.fitStop = ResampleStop::Converged;
        for (const auto& [b, e] : runs) {
            const std::size_t m = e - b;
            RunFit rf;
            if (m < std::size_t(kDeg + 1)) {
                rf.stop = ResampleStop::CannotRefine;
            } else {
                rf = fitRun(p.data() + b, haveW ? w.data() + b : nullptr, m, params.resample, ws.fit);
                res.fitStop = std::max(res.fitStop, rf.stop);
            }
            if (rf.stop != ResampleStop::Converged) {  // keep the deviation promise: pass the run through
                rf.maxDev = 0.0;
                if (!organized)
                    for (std::size_t i = b; i < e; ++i) {
                        outP.push_back(p[i].cast<float>());
                        if (haveW) outW.push_back(w[i]);
                    }
            } else {
                const bool angle = params.resample.mode == ResampleSpacing::ProjectionAngle;
                const double runSpacing = organized ? 0.0 : params.resample.spacing;
                sampleRun(line, haveW ? w.data() + b : nullptr, m, runSpacing, angle, ws.fit, outP, outW, haveW,
                          organized ? src.data() + b : nullptr);
            }
            res.maxFitDeviationMm = std::max(res.maxFitDeviationMm, rf.maxDev);
            res.fitPoles += rf.poles;
        }
        outQ.assign(outW.begin(), outW.end());
    } else if (organized) {
        outPts.assign(line.points.size(), Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN()));
        if (haveW) outQ.assign(line.points.size(), 0.0f);
        else outQ.clear();
        for (std::size_t i = 0; i < p.size(); ++i) {
            outPts[src[i]] = p[i].cast<float>();
            if (haveW) outQ[src[i]] = w[i];
        }
    } else {
        outPts.resize(p.size());
        if (!p.empty()) narrowAll(p.size(), p.data()->data(), outPts.data()->data());
        outQ.assign(w.begin(), w.end());
    }
    // An organized line with no finite point still carries a (zero) weight per cell.
    if (organized && outQ.size() != outPts.size() && (params.weights.enabled || line.hasQuality()))
        outQ.assign(outPts.size(), 0.0f);
    return res;
}

PreprocessResult preprocessScanline(const Scanline& line, const PreprocessParams& params, const Scanline* prev,
                                    const Scanline* next) {
    ScanlinePreprocessor pre(params);
    return pre.process(line, prev, next);
}

void accumulatePreprocessResult(PassPreprocessResult& r, const PreprocessResult& pr) {
    for (const auto& rp : pr.removed) {
        if (rp.reason == RemovalReason::Isolated) ++r.removedIsolated;
        else if (rp.reason == RemovalReason::Spike) ++r.removedSpikes;
        else ++r.removedNotFinite;
    }
    r.maxDisplacementMm = std::max(r.maxDisplacementMm, pr.maxDisplacementMm);
    r.maxFitDeviationMm = std::max(r.maxFitDeviationMm, pr.maxFitDeviationMm);
    if (pr.fitStop == ResampleStop::Converged) ++r.linesConverged;
    else if (pr.fitStop != ResampleStop::NotRun) ++r.linesNotConverged;
}

PassPreprocessResult preprocessPass(ScanPass& pass, const PreprocessParams& params, ProgressSink* progress) {
    PassPreprocessResult r;
    r.inputPoints = pass.pointCount();
    ScanlinePreprocessor pre(params);
    const bool organized = pass.isOrganized();
    std::vector<Scanline> out;
    out.reserve(pass.lines.size());
    const std::size_t n = pass.lines.size();
    for (std::size_t i = 0; i < n; ++i) {
        if (isCancelled(progress)) { r.cancelled = true; break; }
        const Scanline* prev = i > 0 ? &pass.lines[i - 1] : nullptr;
        const Scanline* next = i + 1 < n ? &pass.lines[i + 1] : nullptr;
        if (organized && pass.lines[i].points.size() != std::size_t(pass.gridCols))
            throw InvalidArgument("preprocessPass: organized pass " + std::to_string(pass.passId) + ", line " +
                                  std::to_string(i) + " has " + std::to_string(pass.lines[i].points.size()) +
                                  " points for " + std::to_string(pass.gridCols) + " grid columns");
        const PreprocessResult& pr = organized ? pre.processOrganized(pass.lines[i], prev, next)
                                               : pre.process(pass.lines[i], prev, next);
        accumulatePreprocessResult(r, pr);
        out.push_back(pr.line);
        if ((i & 63) == 0) reportProgress(progress, double(i) / double(n), "preprocessing");
    }
    if (r.cancelled) return r;  // pass untouched
    pass.lines = std::move(out);
    r.outputPoints = pass.pointCount();
    if (organized) {  // measured points, not cells
        r.outputPoints = 0;
        for (const auto& l : pass.lines)
            for (const auto& q : l.points) r.outputPoints += q.allFinite() ? 1 : 0;
    }
    reportProgress(progress, 1.0, "preprocessing");
    return r;
}

}  // namespace qs
