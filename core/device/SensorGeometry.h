#pragma once
/// \file SensorGeometry.h
/// Geometry of a line-laser sensor in the machine frame, and the stage kinematics that map
/// machine-frame points into the stage (world/object) frame.
///
/// Frames (all mm):
/// - machine frame: fixed to the scanner body; sensors do not move in it.
/// - stage (world) frame: fixed to the part on the stage. At stage pose (x, y, a) a point q of
///   the stage frame sits at the machine position  P = c + R(a)(q - c) + x*ex + y*ey,  where
///   R(a) is the rotation by a degrees about the axis through c with unit direction r
///   (right-handed), and ex, ey are the unit directions of the linear axes. So the rotary table
///   rides on the linear axes, and at pose (0, 0, 0) both frames coincide.

#include "core/device/LineProfile.h"
#include "core/scan/ScanPass.h"
#include "core/scan/Scanline.h"

#include <Eigen/Core>
#include <Eigen/Geometry>


namespace qs {

/// The laser fan of one sensor, machine frame.
struct SensorGeometry {
    /// Laser projector origin o (the fan's apex), mm.
    Eigen::Vector3d laserOrigin = Eigen::Vector3d::Zero();
    /// Unit direction d of the fan's centre ray.
    Eigen::Vector3d fanDirection = Eigen::Vector3d::UnitZ();
    /// Unit normal n of the laser plane (n . d = 0).
    Eigen::Vector3d planeNormal = Eigen::Vector3d::UnitY();
    /// Fan angle range, degrees, from d towards n x d.
    double fanMinDeg = -30.0;
    double fanMaxDeg = 30.0;

    /// Unit in-plane lateral direction n x d.
    Eigen::Vector3d lateral() const { return planeNormal.cross(fanDirection).normalized(); }
    /// Machine-frame point of plane coordinates (lateralMm, depthMm).
    Eigen::Vector3d toMachine(double lateralMm, double depthMm) const {
        return laserOrigin + lateralMm * lateral() + depthMm * fanDirection;
    }
    /// Plane coordinates (lateral, depth) of a machine-frame point (projected into the plane).
    Eigen::Vector2d toPlane(const Eigen::Vector3d& p) const {
        const Eigen::Vector3d v = p - laserOrigin;
        return {v.dot(lateral()), v.dot(fanDirection)};
    }
};

/// Stage kinematics in the machine frame (see the file comment for the convention).
struct StageKinematics {
    /// A point c on the rotary axis, mm.
    Eigen::Vector3d axisPoint = Eigen::Vector3d::Zero();
    /// Unit direction r of the rotary axis (positive angles turn right-handed about r).
    Eigen::Vector3d axisDirection = Eigen::Vector3d::UnitZ();
    /// Unit directions of the linear X and Y axes (motion of the part for +1 mm).
    Eigen::Vector3d xDirection = Eigen::Vector3d::UnitX();
    Eigen::Vector3d yDirection = Eigen::Vector3d::UnitY();

    /// Rigid transform stage frame -> machine frame at `pose`.
    Eigen::Isometry3d stageToMachine(const StagePose& pose) const {
        const double a = pose.aDeg * (3.14159265358979323846 / 180.0);
        const Eigen::Matrix3d rot = Eigen::AngleAxisd(a, axisDirection.normalized()).toRotationMatrix();
        Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
        t.linear() = rot;
        t.translation() = axisPoint - rot * axisPoint + pose.xMm * xDirection + pose.yMm * yDirection;
        return t;
    }
    /// Rigid transform machine frame -> stage frame at `pose`.
    Eigen::Isometry3d machineToStage(const StagePose& pose) const { return stageToMachine(pose).inverse(); }
};

/// Builds a world-frame (stage-frame) Scanline from a profile: points, quality and the laser
/// geometry at capture time are all mapped through machineToStage(pose).
Scanline toScanline(const LineProfile& profile, const SensorGeometry& geometry,
                    const StageKinematics& stage, const StagePose& pose);

/// toScanline into an existing Scanline, reusing its vectors' capacity (the session's pooled
/// lines): every field of `out` is overwritten; the result equals toScanline's.
void toScanlineInto(const LineProfile& profile, const SensorGeometry& geometry, const StageKinematics& stage,
                    const StagePose& pose, Scanline& out);

}  // namespace qs
