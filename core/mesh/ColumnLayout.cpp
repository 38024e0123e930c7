#include "core/mesh/ColumnLayout.h"

#include "core/common/Format.h"

#include "core/common/Error.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

namespace qs {
namespace {

constexpr double kPi = 3.14159265358979323846;

std::string num(double v) { return formatNumber(v, 9); }

}  // namespace

void ColumnLayout::validate() const {
    if (cols < 1) throw InvalidArgument("ColumnLayout: cols must be >= 1, got " + std::to_string(cols));
    if (mode == Mode::Organized) {
        if (gridCols < 1)
            throw InvalidArgument("ColumnLayout: organized layout needs gridCols >= 1, got " +
                                  std::to_string(gridCols));
        return;
    }
    if (!(thetaMinRad > -kPi / 2 && thetaMaxRad < kPi / 2 && thetaMinRad <= thetaMaxRad))
        throw InvalidArgument("ColumnLayout: theta range must satisfy -90 < min <= max < 90 deg, got [" +
                              num(thetaMinRad * 180 / kPi) + ", " + num(thetaMaxRad * 180 / kPi) + "] deg");
}

ColumnLayout ColumnLayout::fromSensor(const SensorModel& sensor, const MesherParams& params) {
    ColumnLayout l;
    l.mode = Mode::Angular;
    l.cols = params.cols > 0 ? params.cols : sensor.nominalPointsPerLine;
    if (params.cols < 0)
        throw InvalidArgument("mesher: cols must be >= 0 (0 = points per line), got " + std::to_string(params.cols));
    if (l.cols < 1)
        throw InvalidArgument("mesher: no column count: MesherParams::cols is 0 and sensor '" + sensor.name +
                              "' has nominalPointsPerLine = " + std::to_string(sensor.nominalPointsPerLine));
    l.thetaMinRad = sensor.fanMinDeg * kPi / 180.0;
    l.thetaMaxRad = sensor.fanMaxDeg * kPi / 180.0;
    l.validate();
    return l;
}

ColumnLayout ColumnLayout::fromPass(const ScanPass& pass, const MesherParams& params) {
    if (params.cols < 0)
        throw InvalidArgument("mesher: cols must be >= 0 (0 = points per line), got " + std::to_string(params.cols));
    if (pass.lines.empty()) throw InvalidArgument("mesher: the pass has no scanlines");
    ColumnLayout l;
    if (pass.isOrganized()) {
        l.mode = Mode::Organized;
        l.gridCols = pass.gridCols;
        l.cols = params.cols > 0 ? params.cols : pass.gridCols;
        l.validate();
        return l;
    }
    if (params.thetaRange == ThetaRange::FromSensor) {
        MesherParams p = params;
        if (p.cols == 0 && pass.sensor.nominalPointsPerLine <= 0) {
            std::size_t widest = 0;
            for (const auto& line : pass.lines) widest = std::max(widest, line.points.size());
            p.cols = int(widest);
        }
        return fromSensor(pass.sensor, p);
    }
    l.mode = Mode::Angular;
    std::size_t widest = 0;
    double tMin = std::numeric_limits<double>::infinity();
    double tMax = -std::numeric_limits<double>::infinity();
    for (const auto& line : pass.lines) {
        widest = std::max(widest, line.points.size());
        const Eigen::Vector3d d = line.fanDirection.normalized();
        const Eigen::Vector3d u = line.planeNormal.cross(d).normalized();
        const double ox = line.laserOrigin.x(), oy = line.laserOrigin.y(), oz = line.laserOrigin.z();
        // Extremes of tan(theta) = b / a. Four independent accumulators and selects instead of
        // branches: the divisions pipeline, and the minimum of the rounded quotients is the
        // rounded quotient of the extreme point (rounding is monotonic).
        constexpr int kLanes = 4;
        const double inf = std::numeric_limits<double>::infinity();
        double lo[kLanes] = {inf, inf, inf, inf};
        double hi[kLanes] = {-inf, -inf, -inf, -inf};
        const double dx = d.x(), dy = d.y(), dz = d.z(), ux = u.x(), uy = u.y(), uz = u.z();
        const Eigen::Vector3f* pts = line.points.data();
        const std::size_t n = line.points.size();
        auto tanOf = [&](std::size_t i, double& ql, double& qh) {
            const double vx = double(pts[i].x()) - ox, vy = double(pts[i].y()) - oy, vz = double(pts[i].z()) - oz;
            const double a = vx * dx + vy * dy + vz * dz;
            const double b = vx * ux + vy * uy + vz * uz;
            // Behind the laser, NaN or infinite: unusable (as in the mesher).
            const bool ok = a > 0.0 && std::abs(b) <= std::numeric_limits<double>::max();
            const double q = b / (ok ? a : 1.0);
            ql = ok ? q : inf;
            qh = ok ? q : -inf;
        };
        std::size_t i = 0;
        for (; i + kLanes <= n; i += kLanes) {
            for (int j = 0; j < kLanes; ++j) {
                double ql, qh;
                tanOf(i + std::size_t(j), ql, qh);
                lo[j] = ql < lo[j] ? ql : lo[j];
                hi[j] = qh > hi[j] ? qh : hi[j];
            }
        }
        for (; i < n; ++i) {
            double ql, qh;
            tanOf(i, ql, qh);
            lo[0] = ql < lo[0] ? ql : lo[0];
            hi[0] = qh > hi[0] ? qh : hi[0];
        }
        for (int j = 0; j < kLanes; ++j) {
            tMin = std::min(tMin, lo[j]);
            tMax = std::max(tMax, hi[j]);
        }
    }
    if (!(tMin <= tMax))
        throw InvalidArgument("mesher: the pass has no usable point (all NaN or behind the laser origin)");
    l.cols = params.cols > 0 ? params.cols : int(widest);
    l.thetaMinRad = std::atan(tMin);
    l.thetaMaxRad = std::atan(tMax);
    l.tanMin = tMin;
    l.tanMax = tMax;
    l.validate();
    return l;
}

}  // namespace qs
