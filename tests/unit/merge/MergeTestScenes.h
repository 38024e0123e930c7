#pragma once
// Two simulated line-laser sensors side by side over one object (the session demo's two-sensor
// setup, reduced to core/sim): both look down from z = 300 mm, fans of +-10 deg across x, the stage
// moving along +y; sensor A sits at x = -40 mm, sensor B at x = +40 mm, so their strips overlap in a
// band around x = 0.

#include "core/mesh/MeshPass.h"
#include "core/mesh/QuadGrid.h"
#include "core/sim/ScanSimulator.h"
#include "core/sim/SyntheticSurface.h"

#include <Eigen/Geometry>

#include <cmath>

namespace qs::test {

constexpr double kSensorXMm = 40.0;
constexpr double kStandoffMm = 300.0;
constexpr double kFanHalfDeg = 10.0;

inline SimSensorParams sideSensor(double xMm, int points) {
    SimSensorParams s;
    s.laserOriginMm = {xMm, 0.0, kStandoffMm};
    s.fanDirection = {0.0, 0.0, -1.0};
    s.planeNormal = {0.0, 1.0, 0.0};
    s.fanMinDeg = -kFanHalfDeg;
    s.fanMaxDeg = kFanHalfDeg;
    s.pointsPerLine = points;
    return s;
}

/// The grid the mesher makes of one sensor's pass (world frame, mm).
inline QuadGrid sensorGrid(const SyntheticSurface& surface, double xMm, int points = 256, int lines = 160,
                           double stepMm = 0.5, const std::vector<PlantedHole>& holes = {}) {
    SimScanParams sp;
    sp.holes = holes;
    sp.lines = lines;
    sp.stepMm = {0.0, stepMm, 0.0};
    return meshPass(simulateScan(surface, sideSensor(xMm, points), sp), MesherParams{}).grid;
}

/// A gentle free-form object: a floor at z = 0 with two smooth bumps, one across the overlap band.
inline SyntheticSurface bumpyObject() {
    return SyntheticSurface::heightField(0.0, {{{0.0, 40.0}, 8.0, 18.0}, {{-35.0, 20.0}, 5.0, 10.0}},
                                         {{{0.09, 0.05}, 0.8, 0.3}});
}

/// The grid moved into another frame: knots p -> frame * p (so that pose = frame^-1 undoes it).
inline QuadGrid movedGrid(QuadGrid g, const Eigen::Isometry3d& frame) {
    for (std::size_t i = 0; i < g.knotCount(); ++i)
        if (g.validity()[i]) g.positions()[i] = (frame * g.positions()[i].cast<double>()).cast<float>();
    // The laser geometry of the rows moves with the knots (the shadowed-edge test uses it).
    for (int r = 0; r < g.rows(); ++r) {
        GridRowInfo info = g.rowInfo(r);
        info.laserOrigin = frame * info.laserOrigin;
        info.fanDirection = frame.linear() * info.fanDirection;
        info.planeNormal = frame.linear() * info.planeNormal;
        g.setRowInfo(r, info);
    }
    return g;
}

inline Eigen::Isometry3d testFrame() {
    Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
    t.linear() = Eigen::AngleAxisd(0.7, Eigen::Vector3d(0.3, -0.5, 0.8).normalized()).toRotationMatrix();
    t.translation() = Eigen::Vector3d(120.0, -35.0, 18.0);
    return t;
}

}  // namespace qs::test
