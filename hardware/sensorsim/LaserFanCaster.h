#pragma once
/// \file LaserFanCaster.h
/// Casts a sensor's laser fan onto a scene and decides which hits its camera sees.

#include "core/scene/ProfileRayCaster.h"
#include "core/scene/Scene.h"
#include "hardware/laser/SensorCalibration.h"

#include <memory>
#include <vector>

namespace qs::hw {

struct FanHit {
    double fanAngleDeg = 0.0;
    /// Hit point, machine frame, mm.
    Eigen::Vector3d pointMachine = Eigen::Vector3d::Zero();
    /// Pixel of the hit in the (true) camera.
    Eigen::Vector2d pixel = Eigen::Vector2d::Zero();
    /// Relative brightness in [0, 1]: reflectance * cos(incidence of the laser).
    double brightness = 0.0;
    int objectIndex = -1;
};

class LaserFanCaster {
public:
    /// `truth` supplies intrinsics, camera pose, laser fan and stage kinematics.
    LaserFanCaster(std::shared_ptr<const Scene> scene, const SensorCalibration& truth);

    /// Casts `rays` rays evenly over [fanMinDeg, fanMaxDeg] at stage pose `pose` and appends
    /// the camera-visible hits to `out` (cleared first) in fan order. Returns the number of rays
    /// that hit something (visible or not).
    /// Batched (qs::castFan for the fan, qs::occludedTowards for the camera visibility): the
    /// same hits as castPerRay(). Not thread-safe (reuses scratch buffers); use one caster per thread.
    int cast(const StagePose& pose, int rays, std::vector<FanHit>& out) const;
    /// The same cast with one Scene::intersect() and one Scene::occluded() per ray (the
    /// reference the batched path is tested against).
    int castPerRay(const StagePose& pose, int rays, std::vector<FanHit>& out) const;

private:
    struct Frame;
    Frame frame(const StagePose& pose) const;
    /// Facing / in-image tests; fills `f` (the hit object's `reflectance` given) and the
    /// visibility ray. False when not visible.
    bool prepare(const Frame& fr, double aDeg, const Ray& ray, const RayHit& h, double reflectance, FanHit& f, Ray& vis,
                 double& visMax) const;

    mutable ProfileRayCasterWorkspace m_ws;
    mutable std::vector<Eigen::Vector2d> m_cosSin;  // cos, sin of the fan angles (fixed per ray count)
    mutable std::vector<double> m_angleDeg;         // the fan angles (deg), with m_cosSin
    mutable std::vector<Eigen::Vector3d> m_dirs;
    mutable std::vector<RayHit> m_hits;
    mutable std::vector<Ray> m_visRays;
    mutable std::vector<double> m_visMin, m_visMax;
    mutable std::vector<char> m_occluded;
    mutable std::vector<double> m_reflectance;  // per scene object

    std::shared_ptr<const Scene> m_scene;
    SensorCalibration m_truth;
    SensorGeometry m_geom;
    Eigen::Vector3d m_cameraCentreMachine;
    Eigen::Isometry3d m_machineToCamera;
};

}  // namespace qs::hw
