#include "hardware/sensorsim/CalibrationTargetPoses.h"

#include "core/common/Error.h"

#include <cmath>
#include <random>
#include <string>

namespace qs::hw {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kGoldenAngleDeg = 137.50776405003785;

void validate(const BoardPoseParams& p) {
    auto bad = [](const std::string& m) { throw InvalidArgument("BoardPoseParams: " + m); };
    if (p.count < 1) bad("count must be >= 1, got " + std::to_string(p.count));
    if (!(p.maxTiltDeg >= 0.0 && p.maxTiltDeg <= 60.0)) bad("maxTiltDeg must be in [0, 60], got " + std::to_string(p.maxTiltDeg));
    if (!(p.maxSpinDeg >= 0.0 && p.maxSpinDeg <= 180.0)) bad("maxSpinDeg must be in [0, 180], got " + std::to_string(p.maxSpinDeg));
    if (!(p.minDistanceMm >= 0.0 && p.maxDistanceMm >= p.minDistanceMm))
        bad("need 0 <= minDistanceMm <= maxDistanceMm, got " + std::to_string(p.minDistanceMm) + ", " + std::to_string(p.maxDistanceMm));
    if (p.attemptsPerPose < 1) bad("attemptsPerPose must be >= 1");
}

// Rotation taking the camera's z axis onto `dir` (shortest arc), so a board facing z faces dir.
Eigen::Matrix3d lookAlong(const Eigen::Vector3d& dir) {
    return Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), dir.normalized()).toRotationMatrix();
}

// Board orientation for pose i: facing the viewing ray `dir`, tilted, spun about its normal.
Eigen::Matrix3d orientation(const Eigen::Vector3d& dir, int i, const BoardPoseParams& p, std::mt19937_64& rng) {
    std::uniform_real_distribution<double> uni(-1.0, 1.0);
    const double axisDeg = i * kGoldenAngleDeg + 10.0 * uni(rng);
    const double tiltDeg = p.maxTiltDeg * (0.7 + 0.3 * uni(rng));
    const Eigen::Vector3d axis(std::cos(axisDeg * kPi / 180.0), std::sin(axisDeg * kPi / 180.0), 0.0);
    return lookAlong(dir) * Eigen::AngleAxisd(tiltDeg * kPi / 180.0, axis).toRotationMatrix() *
           Eigen::AngleAxisd(p.maxSpinDeg * uni(rng) * kPi / 180.0, Eigen::Vector3d::UnitZ()).toRotationMatrix();
}

Eigen::Vector3d pixelRay(const CameraIntrinsics& K, double u, double v) {
    const Eigen::Vector2d xy = K.normalize(u, v);
    return {xy.x(), xy.y(), 1.0};
}

void distanceRange(const CalibrationTargetRenderer& r, const BoardPoseParams& p, double& lo, double& hi) {
    lo = p.minDistanceMm;
    hi = p.maxDistanceMm;
    if (hi <= 0.0) {
        const double w = workingDistanceMm(r);
        lo = 0.8 * w;
        hi = 1.2 * w;
    }
}

[[noreturn]] void notFound(const char* what, int i, int count, double lo, double hi) {
    throw InvalidArgument(std::string(what) + ": found no fully visible board pose for pose " + std::to_string(i + 1) + " of " +
                          std::to_string(count) + " at distances " + std::to_string(lo) + " .. " + std::to_string(hi) +
                          " mm; the board may not fit the image (smaller board, larger distance, less tilt)");
}

}  // namespace

double workingDistanceMm(const CalibrationTargetRenderer& r) {
    const LaserPlane& L = r.truth().laserPlaneCamera;
    if (std::fabs(L.normal.z()) > 1e-6) {
        const double z = L.distanceMm / L.normal.z();
        if (z > 0.0) return z;
    }
    const ChessboardParams& b = r.params().board;
    const double boardWidthMm = (b.innerCornersX + 1) * b.squareMm + 2.0 * r.params().marginMm;
    const CameraIntrinsics& K = r.truth().intrinsics;
    return K.fx * boardWidthMm / (0.6 * K.widthPx);
}

std::vector<Eigen::Isometry3d> intrinsicsBoardPoses(const CalibrationTargetRenderer& r, const BoardPoseParams& p) {
    validate(p);
    double lo = 0, hi = 0;
    distanceRange(r, p, lo, hi);
    const CameraIntrinsics& K = r.truth().intrinsics;
    std::mt19937_64 rng(p.seed);
    std::uniform_real_distribution<double> uni(0.0, 1.0);
    std::vector<Eigen::Isometry3d> out;
    for (int i = 0; i < p.count; ++i) {
        bool found = false;
        for (int a = 0; a < p.attemptsPerPose && !found; ++a) {
            // Stratified distance (pose i in its slice of the range), random image position.
            const double z = lo + (hi - lo) * (p.count == 1 ? uni(rng) : (double((i * 7) % p.count) + uni(rng)) / p.count);
            const Eigen::Vector3d ray = pixelRay(K, K.widthPx * (0.2 + 0.6 * uni(rng)), K.heightPx * (0.2 + 0.6 * uni(rng)));
            Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
            t.linear() = orientation(ray, i, p, rng);
            t.translation() = ray * z - t.linear() * r.boardCentre();
            if (r.fullyVisible(t)) {
                out.push_back(t);
                found = true;
            }
        }
        if (!found) notFound("intrinsicsBoardPoses", i, p.count, lo, hi);
    }
    return out;
}

std::vector<Eigen::Isometry3d> laserPlaneBoardPoses(const CalibrationTargetRenderer& r, const BoardPoseParams& p) {
    validate(p);
    double lo = 0, hi = 0;
    distanceRange(r, p, lo, hi);
    const CameraIntrinsics& K = r.truth().intrinsics;
    const LaserPlane& L = r.truth().laserPlaneCamera;
    std::mt19937_64 rng(p.seed);
    std::uniform_real_distribution<double> uni(0.0, 1.0);
    std::vector<Eigen::Isometry3d> out;
    for (int i = 0; i < p.count; ++i) {
        bool found = false;
        for (int a = 0; a < p.attemptsPerPose && !found; ++a) {
            const Eigen::Vector3d ray = pixelRay(K, K.widthPx * (0.35 + 0.3 * uni(rng)), K.heightPx * (0.25 + 0.5 * uni(rng)));
            double s = 0.0;
            if (!L.intersectRayFromOrigin(ray, s)) continue;
            const Eigen::Vector3d centre = s * ray;
            if (centre.z() < lo || centre.z() > hi) continue;
            Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
            t.linear() = orientation(ray, i, p, rng);
            t.translation() = centre - t.linear() * r.boardCentre();
            const double cosToPlane = std::fabs(t.linear().col(2).dot(L.normal));
            if (cosToPlane > std::cos(25.0 * kPi / 180.0)) continue;  // board (nearly) in the laser plane
            if (r.fullyVisible(t) && r.laserLightsBoard(t)) {
                out.push_back(t);
                found = true;
            }
        }
        if (!found) notFound("laserPlaneBoardPoses", i, p.count, lo, hi);
    }
    return out;
}

}  // namespace qs::hw
