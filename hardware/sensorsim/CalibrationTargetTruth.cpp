#include "hardware/sensorsim/CalibrationTargetTruth.h"

#include "core/common/Error.h"

#include <algorithm>
#include <cmath>
#include <string>

namespace qs::hw {

IntrinsicsVsTruth compareIntrinsics(const CameraIntrinsics& e, const CameraIntrinsics& t, double coverage) {
    e.validate();
    t.validate();
    if (e.widthPx != t.widthPx || e.heightPx != t.heightPx)
        throw InvalidArgument("compareIntrinsics: image sizes differ: " + std::to_string(e.widthPx) + "x" + std::to_string(e.heightPx) +
                              " vs truth " + std::to_string(t.widthPx) + "x" + std::to_string(t.heightPx));
    if (!(coverage > 0.0 && coverage <= 1.0)) throw InvalidArgument("compareIntrinsics: coverage must be in (0, 1]");
    IntrinsicsVsTruth r;
    r.fxErrorPercent = 100.0 * (e.fx - t.fx) / t.fx;
    r.fyErrorPercent = 100.0 * (e.fy - t.fy) / t.fy;
    r.cxErrorPx = e.cx - t.cx;
    r.cyErrorPx = e.cy - t.cy;
    const double u0 = 0.5 * (1.0 - coverage) * (t.widthPx - 1), v0 = 0.5 * (1.0 - coverage) * (t.heightPx - 1);
    for (int i = 0; i <= 16; ++i)
        for (int j = 0; j <= 12; ++j) {
            const Eigen::Vector2d xy = t.normalize(u0 + i * coverage * (t.widthPx - 1) / 16.0, v0 + j * coverage * (t.heightPx - 1) / 12.0);
            const Eigen::Vector3d p(xy.x(), xy.y(), 1.0);
            r.projectionMaxPx = std::max(r.projectionMaxPx, (e.project(p) - t.project(p)).norm());
        }
    return r;
}

PlaneVsTruth comparePlane(const LaserPlane& e, const LaserPlane& t, const Eigen::Vector3d& pointOnTruth) {
    PlaneVsTruth r;
    const double c = e.normal.normalized().dot(t.normal.normalized());
    const double sign = c < 0.0 ? -1.0 : 1.0;
    r.normalAngleDeg = std::acos(std::min(1.0, sign * c)) * 180.0 / 3.14159265358979323846;
    r.offsetMm = std::fabs(sign * e.distanceMm - t.distanceMm);
    r.atPointMm = std::fabs(e.signedDistance(pointOnTruth));
    return r;
}

}  // namespace qs::hw
