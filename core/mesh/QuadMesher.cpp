#include "core/mesh/QuadMesher.h"

#include "core/common/Format.h"

#include "core/common/Error.h"
#include "core/mesh/FaceOrientation.h"
#include "core/mesh/ProjectionKernels.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>

namespace qs {
namespace {

constexpr int kSpacingSamples = 64;

std::string num(double v) { return formatNumber(v, 9); }

bool finite3(const Eigen::Vector3f& p) noexcept {
    return std::isfinite(p.x()) && std::isfinite(p.y()) && std::isfinite(p.z());
}

void checkParams(const MesherParams& p) {
    if (!(p.maxGapFactor > 0.0) || !std::isfinite(p.maxGapFactor))
        throw InvalidArgument("mesher: maxGapFactor must be > 0, got " + num(p.maxGapFactor));
    if (!(p.nominalSpacingMm >= 0.0) || !std::isfinite(p.nominalSpacingMm))
        throw InvalidArgument("mesher: nominalSpacingMm must be >= 0 (0 = per-line median), got " +
                              num(p.nominalSpacingMm));
    if (p.fillGapsMaxKnots < 0)
        throw InvalidArgument("mesher: fillGapsMaxKnots must be >= 0, got " + std::to_string(p.fillGapsMaxKnots));
    if (p.reserveRows < 0)
        throw InvalidArgument("mesher: reserveRows must be >= 0, got " + std::to_string(p.reserveRows));
}

}  // namespace

QuadMesher::QuadMesher(const MesherParams& params, const SensorModel& sensor)
    : QuadMesher(params, ColumnLayout::fromSensor(sensor, params)) {}

QuadMesher::QuadMesher(const MesherParams& params, const SensorModel& sensor, QuadGrid&& storage)
    : QuadMesher(params, ColumnLayout::fromSensor(sensor, params), std::move(storage)) {}

QuadMesher::QuadMesher(const MesherParams& params, const ColumnLayout& layout)
    : QuadMesher(params, layout, QuadGrid()) {}

QuadMesher::QuadMesher(const MesherParams& params, const ColumnLayout& layout, QuadGrid&& storage)
    : m_params(params), m_layout(layout), m_gaps(params.fillGapsMaxKnots), m_avx2(projection::haveAvx2()) {
    checkParams(params);
    m_layout.validate();
    m_grid = std::move(storage);
    m_grid.reset(m_layout.cols);
    if (params.reserveRows > 0) reserve(params.reserveRows, true);
    if (m_layout.mode == ColumnLayout::Mode::Angular) {
        const int cols = m_layout.cols;
        const double step = cols > 1 ? (m_layout.thetaMaxRad - m_layout.thetaMinRad) / double(cols - 1) : 0.0;
        m_tan.resize(std::size_t(cols));
        for (int c = 0; c < cols; ++c) m_tan[std::size_t(c)] = std::tan(m_layout.thetaMinRad + double(c) * step);
        if (std::isfinite(m_layout.tanMin) && std::isfinite(m_layout.tanMax) && cols > 1) {
            // Batch range from the data: the extreme points define the end columns exactly.
            m_tan.front() = m_layout.tanMin;
            m_tan.back() = m_layout.tanMax;
        }
        // The column walk relies on a non-decreasing table.
        for (std::size_t c = 1; c < m_tan.size(); ++c) m_tan[c] = std::max(m_tan[c], m_tan[c - 1]);
        m_grid.setColumnAngles(m_layout.thetaMinRad, step);
        // A run covers columns up to this far (in tan theta) beyond its end points: 1/1000 of a
        // column, far above the rounding of float points (~1e-7 relative), so that the end
        // columns of a range equal to the data's or the fan's limits are not lost to rounding.
        m_endTolTan = cols > 1 ? 1e-3 * (m_tan.back() - m_tan.front()) / double(cols - 1) : 1e-9;
        // The fast path's walk compares against tan - tol (increasing theta) or tan + tol
        // (decreasing), with an infinite sentinel past the last column in walking direction, so
        // that its inner loop needs no bounds test (a > 0 there: a * inf never passes).
        m_tanLo.resize(std::size_t(cols) + 1);
        m_tanHi.resize(std::size_t(cols) + 1);
        for (int c = 0; c < cols; ++c) {
            m_tanLo[std::size_t(c)] = m_tan[std::size_t(c)] - m_endTolTan;
            m_tanHi[std::size_t(c) + 1] = m_tan[std::size_t(c)] + m_endTolTan;
        }
        m_tanLo[std::size_t(cols)] = std::numeric_limits<double>::infinity();
        m_tanHi[0] = -std::numeric_limits<double>::infinity();
    }
    m_samples.reserve(kSpacingSamples);
    // Scratch for lines of up to `cols` points (the default column count is the sensor's points
    // per line), touched once (grow, then shrink): the first push neither allocates nor faults.
    // Longer lines grow it once.
    m_a.resize(std::size_t(m_layout.cols));
    m_b.resize(std::size_t(m_layout.cols));
    m_seg.resize(std::size_t(m_layout.cols));
    m_len2.resize(std::size_t(m_layout.cols));
    m_a.clear();
    m_len2.clear();
    m_b.clear();
    m_seg.clear();
}

void QuadMesher::reserve(int rows, bool pretouch) {
    if (rows < 0) throw InvalidArgument("QuadMesher::reserve: rows must be >= 0, got " + std::to_string(rows));
    m_grid.reserveRows(rows, pretouch);
    // Gap tracker tables for 8 runs of invalid knots per row (a scan has a few: the borders,
    // holes, occlusions), 480 bytes per row against the row's 21 bytes per knot, and a gap
    // report of 2 gaps per row. These tables are always pre-touched: they are about 1 % of the
    // grid (a few ms for a 2000-row pass), and on this kind of VM every first-touch page fault
    // costs about 15 us inside the push that takes it.
    m_gaps.reserve(std::size_t(rows) * 8, m_layout.cols, true);
}

QuadGrid QuadMesher::takeGrid() {
    finish();
    return std::move(m_grid);
}

void QuadMesher::finish() {
    if (m_finished) return;
    m_gaps.finish();
    // One winding decision per pass, kept with the grid (every face writer then uses it).
    m_grid.setFaceWinding(decideFaceWinding(m_grid));
    m_finished = true;
}

double QuadMesher::maxGapSquared(const Scanline& line, bool allFinite) {
    const double f2 = m_params.maxGapFactor * m_params.maxGapFactor;
    if (m_params.nominalSpacingMm > 0.0) return f2 * m_params.nominalSpacingMm * m_params.nominalSpacingMm;
    const std::size_t n = line.points.size();
    if (n < 2) return std::numeric_limits<double>::infinity();
    // Median of the squared lengths of up to kSpacingSamples evenly spaced segments.
    auto& s = m_samples;
    s.clear();
    const std::size_t segs = n - 1;
    const std::size_t take = std::min<std::size_t>(segs, kSpacingSamples);
    // i = floor(j * segs / take), stepped without a division per sample.
    const std::size_t stepQ = segs / take, stepR = segs % take;
    std::size_t i = 0, rem = 0;
    for (std::size_t j = 0; j < take; ++j) {
        const Eigen::Vector3f& p = line.points[i];
        const Eigen::Vector3f& q = line.points[i + 1];
        i += stepQ;
        rem += stepR;
        if (rem >= take) {
            rem -= take;
            ++i;
        }
        if (!allFinite && (!finite3(p) || !finite3(q))) continue;
        const double d2 = (q.cast<double>() - p.cast<double>()).squaredNorm();
        if (d2 > 0.0) s.push_back(d2);
    }
    if (s.empty()) return std::numeric_limits<double>::infinity();
    auto mid = s.begin() + std::ptrdiff_t(s.size() / 2);
    std::nth_element(s.begin(), mid, s.end());
    return f2 * *mid;
}

ChangedRegion QuadMesher::push(const Scanline& line) {
    if (m_finished) throw std::logic_error("QuadMesher::push after finish()");
    if (m_layout.mode == ColumnLayout::Mode::Organized) {
        if (int(line.points.size()) != m_layout.gridCols)
            throw InvalidArgument("mesher: organized scanline " + std::to_string(line.id) + " has " +
                                  std::to_string(line.points.size()) + " points, expected gridCols = " +
                                  std::to_string(m_layout.gridCols));
    } else {
        const double dn = line.fanDirection.norm();
        const double nn = line.planeNormal.norm();
        if (!line.laserOrigin.allFinite() || !std::isfinite(dn) || !std::isfinite(nn) ||
            std::abs(dn - 1.0) > 1e-3 || std::abs(nn - 1.0) > 1e-3 ||
            std::abs(line.fanDirection.dot(line.planeNormal)) > 1e-3)
            throw InvalidArgument("mesher: scanline " + std::to_string(line.id) +
                                  " has unusable laser geometry: need a finite origin and unit, orthogonal "
                                  "fan direction d and plane normal n (|d| = " + num(dn) + ", |n| = " + num(nn) +
                                  ", d.n = " + num(line.fanDirection.dot(line.planeNormal)) + ")");
    }
    if (!line.quality.empty() && line.quality.size() != line.points.size())
        throw InvalidArgument("mesher: scanline " + std::to_string(line.id) + " has " +
                              std::to_string(line.quality.size()) + " quality values for " +
                              std::to_string(line.points.size()) + " points");

    // Every path below writes each position of the row exactly once (no zeroing pass first):
    // the single-run fast path every column, the others after zeroing the row themselves.
    const int row = m_grid.appendRowPositionsUnset();
    GridRowInfo info;
    info.lineId = line.id;
    info.timestampS = line.timestampS;
    info.laserOrigin = line.laserOrigin;
    info.fanDirection = line.fanDirection;
    info.planeNormal = line.planeNormal;
    m_grid.setRowInfo(row, info);

    if (m_layout.mode == ColumnLayout::Mode::Organized) mapOrganized(line, row);
    else projectAngular(line, row);
    ++m_stats.linesPushed;
    m_stats.pointsIn += line.points.size();

    ChangedRegion changed;
    changed.include(row, row, 0, m_layout.cols - 1);
    m_gaps.addRow(m_grid, row, changed);
    return changed;
}

namespace {

/// Writes the knots of one grid row (pass 2 of projectAngular).
struct KnotSink {
    Eigen::Vector3f* pos;
    float* wgt;
    std::uint8_t* val;
    const Eigen::Vector3f* pts;
    const double* A;
    const double* B;
    const float* quality;  ///< null = weight 1
    double ox, oy, oz;
    bool zbuffer;          ///< a previous run of this line may have written the knot
    std::size_t overlaps;

    /// Knot of column c (tan theta = t) on the segment i0 -> i1: the exact intersection of the
    /// column ray with the segment in the laser plane, s clamped to [0, 1] (end tolerance).
    inline void emit(std::size_t i0, std::size_t i1, int c, double t) {
        const double s = projection::segmentParameter(A, B, i0, i1, t);
        const Eigen::Vector3f& p0 = pts[i0];
        const Eigen::Vector3f& p1 = pts[i1];
        const double x = double(p0.x()) + s * (double(p1.x()) - double(p0.x()));
        const double y = double(p0.y()) + s * (double(p1.y()) - double(p0.y()));
        const double z = double(p0.z()) + s * (double(p1.z()) - double(p0.z()));
        if (zbuffer && val[c]) {
            // z-buffer between runs: keep the candidate nearest to the laser origin.
            ++overlaps;
            const Eigen::Vector3f& old = pos[c];
            const double ex = double(old.x()) - ox, ey = double(old.y()) - oy, ez = double(old.z()) - oz;
            const double ro = ex * ex + ey * ey + ez * ez;
            const double rn = (x - ox) * (x - ox) + (y - oy) * (y - oy) + (z - oz) * (z - oz);
            if (!(rn < ro)) return;
        }
        pos[c] = Eigen::Vector3f(float(x), float(y), float(z));
        wgt[c] = quality ? float(double(quality[i0]) + s * (double(quality[i1]) - double(quality[i0]))) : 1.0f;
        val[c] = 1;
    }
};

/// End of a run whose last segment is is -> ip: emits the columns within the end tolerance beyond
/// its last point; returns the next column.
int closeRun(KnotSink& sink, const double* tk, int cols, double tol, int dir, int k, std::size_t is,
             std::size_t ip) {
    const double a = sink.A[ip], b = sink.B[ip];
    if (dir > 0) {
        for (; k < cols && a * (tk[k] - tol) <= b; ++k) sink.emit(is, ip, k, tk[k]);
    } else {
        for (; k >= 0 && a * (tk[k] + tol) >= b; --k) sink.emit(is, ip, k, tk[k]);
    }
    return k;
}

}  // namespace

void QuadMesher::projectAngular(const Scanline& line, int row) {
    const int cols = m_layout.cols;
    const std::size_t base = m_grid.index(row, 0);
    Eigen::Vector3f* pos = m_grid.positions().data() + base;
    float* wgt = m_grid.weights().data() + base;
    std::uint8_t* val = m_grid.validity().data() + base;
    const double* tk = m_tan.data();
    const double tol = m_endTolTan;

    const Eigen::Vector3d d = line.fanDirection.normalized();
    const Eigen::Vector3d u = line.planeNormal.cross(d).normalized();
    const double ox = line.laserOrigin.x(), oy = line.laserOrigin.y(), oz = line.laserOrigin.z();
    const double dx = d.x(), dy = d.y(), dz = d.z();
    const double ux = u.x(), uy = u.y(), uz = u.z();
    const bool hasQ = !line.quality.empty();
    const float* quality = hasQ ? line.quality.data() : nullptr;
    const Eigen::Vector3f* pts = line.points.data();
    const std::size_t n = line.points.size();

    // Pass 1: plane coordinates a = (p - o) . d, b = (p - o) . (n x d) of every point (theta =
    // atan2(b, a) is never evaluated; unusable points, NaN or behind the laser, get a = -1) and
    // the squared segment lengths for the bridging test (ProjectionKernels.h).
    m_a.resize(n);
    m_b.resize(n);
    m_len2.resize(n);
    double* A = m_a.data();
    double* B = m_b.data();
    const projection::PlaneFrame frame{ox, oy, oz, dx, dy, dz, ux, uy, uz};
    const std::size_t skipped = projection::planeCoordinates(pts, n, frame, A, B, m_len2.data(), m_avx2);
    // After pass 1 the line is in cache: the spacing samples cost no memory traffic.
    // (Pass 1 finds every point finite when none is unusable: a NaN or infinite coordinate
    // makes a or b NaN or infinite.)
    const double maxGap2 = maxGapSquared(line, skipped == 0);
    if (skipped == 0 && n >= 2) {
        // Signs of theta_i - theta_{i-1} (cross products as in pass 2): a line with one strictly
        // monotonic run (all of one sign) and no skipped point takes the fast path, which tests
        // the signs on its way (ProjectionKernels.h, singleRunKnots) and gives up otherwise.
        const double cross1 = A[0] * B[1] - B[0] * A[1];
        const int dir = cross1 > 0.0 ? 1 : cross1 < 0.0 ? -1 : 0;
        if (dir != 0) {
            if (projectSingleRun(line, row, maxGap2, dir)) {
                m_stats.runs += 1;
                return;
            }
            // Not one run: the general walk below writes only the knots it reaches, so undo the
            // fast path's weights and validity (positions are zeroed below anyway).
            std::memset(static_cast<void*>(wgt), 0, std::size_t(cols) * sizeof(float));
            std::memset(static_cast<void*>(val), 0, std::size_t(cols));
        }
    }

    // The general walk writes only the knots it reaches (and the z-buffer reads them): zero the
    // row's positions first (invalid knots hold 0, as in the fast path).
    std::memset(static_cast<void*>(pos), 0, std::size_t(cols) * sizeof(Eigen::Vector3f));
    // Pass 2: walk the columns along the line. ip = previous point, is = start of the last
    // segment. All state is in plain locals (no lambda captures) so that it stays in registers.
    KnotSink sink{pos, wgt, val, pts, A, B, hasQ ? quality : nullptr, ox, oy, oz, false, 0};
    int dir = 0;  // +1 theta increasing, -1 decreasing, 0 = run just started
    int k = 0;    // next column to emit in the current run
    bool havePrev = false, lastBridged = false;
    std::size_t ip = 0, is = 0, runs = 0;

    for (std::size_t i = 0; i < n; ++i) {
        const double a = A[i], b = B[i];
        if (!(a > 0.0)) {
            if (havePrev && dir != 0 && lastBridged) k = closeRun(sink, tk, cols, tol, dir, k, is, ip);
            havePrev = false;
            continue;
        }
        if (!havePrev) {
            havePrev = true;
            dir = 0;
            ++runs;
            sink.zbuffer = runs > 1;
            ip = i;
            continue;
        }
        const double cross = A[ip] * b - B[ip] * a;  // sign of theta_i - theta_{i-1}
        if (cross == 0.0) {
            ip = i;
            continue;
        }
        const int sdir = cross > 0.0 ? 1 : -1;
        if (dir == 0) {
            dir = sdir;
            const double t0 = B[ip] / A[ip];
            if (dir > 0) k = int(std::lower_bound(tk, tk + cols, t0 - tol) - tk);
            else k = int(std::upper_bound(tk, tk + cols, t0 + tol) - tk) - 1;
        } else if (sdir != dir) {
            // Theta reverses: the reversing segment joins two runs and is not interpolated.
            if (lastBridged) k = closeRun(sink, tk, cols, tol, dir, k, is, ip);
            ++runs;
            sink.zbuffer = true;
            dir = 0;
            ip = i;
            continue;
        }
        const float ex = pts[i].x() - pts[ip].x(), ey = pts[i].y() - pts[ip].y(), ez = pts[i].z() - pts[ip].z();
        const bool bridge = double(ex) * ex + double(ey) * ey + double(ez) * ez <= maxGap2;
        // A segment takes the columns up to `tol` beyond its end point (s clamps to 1 there):
        // a column that coincides with a point up to rounding then always goes to the segment
        // ending at that point, which keeps the walk's branches predictable when the columns
        // are aligned with the fan rays (cols = points per line over the fan range).
        if (dir > 0) {
            if (bridge) {
                for (; k < cols && a * (tk[k] - tol) <= b; ++k) sink.emit(ip, i, k, tk[k]);
            } else {
                while (k < cols && a * (tk[k] - tol) <= b) ++k;
            }
        } else {
            if (bridge) {
                for (; k >= 0 && a * (tk[k] + tol) >= b; --k) sink.emit(ip, i, k, tk[k]);
            } else {
                while (k >= 0 && a * (tk[k] + tol) >= b) --k;
            }
        }
        lastBridged = bridge;
        is = ip;
        ip = i;
    }
    if (havePrev && dir != 0 && lastBridged) closeRun(sink, tk, cols, tol, dir, k, is, ip);
    const std::size_t overlaps = sink.overlaps;
    m_stats.pointsSkipped += skipped;
    m_stats.runs += runs;
    m_stats.overlapKnots += overlaps;
}

bool QuadMesher::projectSingleRun(const Scanline& line, int row, double maxGap2, int dir) {
    // The common case, one strictly monotonic run with every point usable, in two phases that
    // give exactly the knots of the general walk in projectAngular:
    //  A. the same column walk, but it only records which segment owns each column (0 = the
    //     segment is not bridged); its loop exits are data-dependent branches, so the body is
    //     kept tiny;
    //  B. one independent knot per column (no loop-carried dependency: the divisions of
    //     neighbouring knots overlap, and the only branch, bridged or not, is predictable).
    // No z-buffer: a single run writes each column at most once. The closing step of the general
    // walk (closeRun) adds nothing here: its test is that of the last segment's loop.
    const int cols = m_layout.cols;
    const std::size_t base = m_grid.index(row, 0);
    const double* tk = m_tan.data();
    const double tol = m_endTolTan;
    const double* A = m_a.data();
    const double* B = m_b.data();
    const double* L = m_len2.data();
    const Eigen::Vector3f* pts = line.points.data();
    const std::size_t n = line.points.size();
    m_seg.resize(std::size_t(cols));
    std::int32_t* seg = m_seg.data();

    // tan -/+ tol with an infinite sentinel beyond the last column (see the constructor): the
    // same comparisons as a * (tk[k] - tol) <= b and a * (tk[k] + tol) >= b, bit for bit,
    // without a bounds test (every a > 0 on this path).
    const double t0 = B[0] / A[0];
    const int kStart = dir > 0 ? int(std::lower_bound(tk, tk + cols, t0 - tol) - tk)
                               : int(std::upper_bound(tk, tk + cols, t0 + tol) - tk) - 1;
    const projection::ColumnTables tables{tk, m_tanLo.data(), m_tanHi.data() + 1, cols};  // hi[-1] = -inf
    // Every position of the row is written here, once (the row was appended without zeroing
    // them): the run's columns by the kernel, 0 outside them and for unbridged columns.
    Eigen::Vector3f* pos = m_grid.positions().data() + base;
    const projection::KnotRow out{pos, m_grid.weights().data() + base, m_grid.validity().data() + base};
    int kLo = 0, kHi = -1;  // visited columns [kLo, kHi]
    if (!projection::singleRunKnots(pts, line.quality.empty() ? nullptr : line.quality.data(), A, B, L, maxGap2, n,
                                    dir, kStart, tables, seg, out, kLo, kHi, m_avx2))
        return false;
    kLo = std::max(kLo, 0);
    kHi = std::min(kHi, cols - 1);
    const Eigen::Vector3f zero = Eigen::Vector3f::Zero();
    for (int k = 0; k < kLo; ++k) pos[k] = zero;
    for (int k = std::max(kHi + 1, kLo); k < cols; ++k) pos[k] = zero;
    return true;
}

void QuadMesher::mapOrganized(const Scanline& line, int row) {
    const int cols = m_layout.cols;
    const int gridCols = m_layout.gridCols;
    const bool hasQ = !line.quality.empty();
    const Eigen::Vector3f* pts = line.points.data();
    std::size_t skipped = 0;
    // Invalid knots hold position 0 (the row was appended without zeroing its positions).
    std::memset(static_cast<void*>(m_grid.positions().data() + m_grid.index(row, 0)), 0,
                std::size_t(cols) * sizeof(Eigen::Vector3f));
    if (cols == gridCols) {
        for (int c = 0; c < cols; ++c) {
            if (finite3(pts[c])) m_grid.setKnot(row, c, pts[c], hasQ ? line.quality[std::size_t(c)] : 1.0f);
            else ++skipped;
        }
    } else {
        const double maxGap2 = maxGapSquared(line, false);
        for (int c = 0; c < cols; ++c) {
            const double uCol = cols > 1 ? double(c) * double(gridCols - 1) / double(cols - 1) : 0.0;
            const int i0 = std::min(int(uCol), gridCols - 1);
            const double s = uCol - double(i0);
            if (s < 1e-12 || i0 + 1 >= gridCols) {
                if (finite3(pts[i0])) m_grid.setKnot(row, c, pts[i0], hasQ ? line.quality[std::size_t(i0)] : 1.0f);
                continue;
            }
            const Eigen::Vector3f& p = pts[i0];
            const Eigen::Vector3f& q = pts[i0 + 1];
            if (!finite3(p) || !finite3(q)) continue;
            const Eigen::Vector3d e = q.cast<double>() - p.cast<double>();
            if (e.squaredNorm() > maxGap2) continue;
            const float w = hasQ ? float((1.0 - s) * line.quality[std::size_t(i0)] + s * line.quality[std::size_t(i0 + 1)])
                                 : 1.0f;
            m_grid.setKnot(row, c, (p.cast<double>() + s * e).cast<float>(), w);
        }
        for (int c = 0; c < gridCols; ++c)
            if (!finite3(pts[c])) ++skipped;
    }
    m_stats.pointsSkipped += skipped;
    m_stats.runs += 1;
}

}  // namespace qs
