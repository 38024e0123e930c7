#include "hardware/sensorsim/LaserFanCaster.h"

#include "core/common/Error.h"

#include <cmath>

namespace qs::hw {

LaserFanCaster::LaserFanCaster(std::shared_ptr<const Scene> scene, const SensorCalibration& truth)
    : m_scene(std::move(scene)), m_truth(truth) {
    if (!m_scene) throw InvalidArgument("LaserFanCaster: scene is null");
    m_truth.validate();
    m_geom = m_truth.geometry();
    m_cameraCentreMachine = m_truth.cameraToMachine.translation();
    m_machineToCamera = m_truth.cameraToMachine.inverse();
}

struct LaserFanCaster::Frame {
    Eigen::Isometry3d s2m;
    Eigen::Vector3d originS, dS, lS, camS;
    double a0, a1;
    /// No lens distortion: the pixel is f * X / Z + c, the values CameraIntrinsics::project()
    /// computes then (its distortion terms add exact zeros), without its calls.
    bool pinhole;
    double uMax, vMax;  // the last pixel centres, widthPx - 1 and heightPx - 1 (once per cast)
};

LaserFanCaster::Frame LaserFanCaster::frame(const StagePose& pose) const {
    Frame fr;
    const Eigen::Isometry3d m2s = m_truth.stage.machineToStage(pose);
    fr.s2m = m2s.inverse();
    fr.originS = m2s * m_geom.laserOrigin;
    fr.dS = m2s.linear() * m_geom.fanDirection;
    fr.lS = m2s.linear() * m_geom.lateral();
    fr.camS = m2s * m_cameraCentreMachine;
    fr.a0 = m_geom.fanMinDeg;
    fr.a1 = m_geom.fanMaxDeg;
    fr.pinhole = !m_truth.intrinsics.hasDistortion();
    fr.uMax = m_truth.intrinsics.widthPx - 1.0;
    fr.vMax = m_truth.intrinsics.heightPx - 1.0;
    return fr;
}

namespace {
constexpr double kVisEps = 1e-4;  // visibility rays start/stop this far from the point / camera, mm

double rayAngleDeg(double a0, double a1, int i, int rays) {
    return rays == 1 ? 0.5 * (a0 + a1) : a0 + (a1 - a0) * double(i) / double(rays - 1);
}
}  // namespace

// Inlined into cast() (its per-hit loop; 0.1 M instructions per profile less than the call).
[[gnu::always_inline]] inline bool LaserFanCaster::prepare(const Frame& fr, double aDeg, const Ray& ray, const RayHit& h,
                                                           double reflectance, FanHit& f, Ray& vis, double& visMax) const {
    const CameraIntrinsics& K = m_truth.intrinsics;
    // Camera visibility: facing the camera, inside the image, nothing in between.
    const Eigen::Vector3d toCam = fr.camS - h.point;
    const double dist = toCam.norm();
    const Eigen::Vector3d toCamU = toCam / dist;
    // Mesh normals follow the winding; accept either side that the laser lights.
    Eigen::Vector3d nrm = h.normal;
    if (nrm.dot(ray.direction) > 0) nrm = -nrm;
    if (nrm.dot(toCamU) <= 1e-6) return false;
    const Eigen::Vector3d pm = fr.s2m * h.point;
    const Eigen::Vector3d pc = m_machineToCamera * pm;
    Eigen::Vector2d px;
    if (!fr.pinhole) {
        px = K.project(pc);
    } else {
        if (!(pc.z() > 0.0)) return false;  // project() gives NaN: not in the image
        px = Eigen::Vector2d(K.fx * (pc.x() / pc.z()) + K.cx, K.fy * (pc.y() / pc.z()) + K.cy);
    }
    if (!(px.x() >= 0.0 && px.y() >= 0.0 && px.x() <= fr.uMax && px.y() <= fr.vMax)) return false;
    vis = Ray{h.point + kVisEps * toCamU, toCamU};
    visMax = dist - 2 * kVisEps;
    f.fanAngleDeg = aDeg;
    f.pointMachine = pm;
    f.pixel = px;
    const double cosInc = -nrm.dot(ray.direction) / ray.direction.norm();
    f.brightness = std::max(0.0, cosInc) * reflectance;
    f.objectIndex = h.objectIndex;
    return true;
}

int LaserFanCaster::castPerRay(const StagePose& pose, int rays, std::vector<FanHit>& out) const {
    out.clear();
    if (rays <= 0) return 0;
    const Frame fr = frame(pose);
    int hits = 0;
    for (int i = 0; i < rays; ++i) {
        const double aDeg = rayAngleDeg(fr.a0, fr.a1, i, rays);
        const double a = aDeg * (3.14159265358979323846 / 180.0);
        const Ray ray{fr.originS, std::cos(a) * fr.dS + std::sin(a) * fr.lS};
        RayHit h;
        if (!m_scene->intersect(ray, 1e-6, 1e7, h)) continue;
        ++hits;
        FanHit f;
        Ray vis;
        double visMax = 0;
        if (!prepare(fr, aDeg, ray, h, m_scene->object(std::size_t(h.objectIndex)).reflectance, f, vis, visMax)) continue;
        if (m_scene->occluded(vis, 0.0, visMax)) continue;
        out.push_back(f);
    }
    return hits;
}

int LaserFanCaster::cast(const StagePose& pose, int rays, std::vector<FanHit>& out) const {
    if (rays <= 0) {
        out.clear();
        return 0;
    }
    const Frame fr = frame(pose);
    // The fan angles do not depend on the pose: their cosines and sines are computed once per
    // ray count (the same values castPerRay() computes per ray).
    if (m_cosSin.size() != std::size_t(rays) || m_angleDeg.size() != std::size_t(rays)) {
        m_cosSin.resize(std::size_t(rays));
        m_angleDeg.resize(std::size_t(rays));
        for (int i = 0; i < rays; ++i) {
            m_angleDeg[std::size_t(i)] = rayAngleDeg(fr.a0, fr.a1, i, rays);
            const double a = m_angleDeg[std::size_t(i)] * (3.14159265358979323846 / 180.0);
            m_cosSin[std::size_t(i)] = Eigen::Vector2d(std::cos(a), std::sin(a));
        }
    }
    m_dirs.resize(std::size_t(rays));
    for (int i = 0; i < rays; ++i)
        m_dirs[std::size_t(i)] = m_cosSin[std::size_t(i)].x() * fr.dS + m_cosSin[std::size_t(i)].y() * fr.lS;
    const int hits = castFan(*m_scene, fr.originS, m_dirs, 1e-6, 1e7, m_hits, m_ws);
    m_reflectance.resize(m_scene->size());
    for (std::size_t j = 0; j < m_scene->size(); ++j) m_reflectance[j] = m_scene->object(j).reflectance;
    // The candidates go straight into `out` (kept at its size between calls, so no element is
    // constructed again), the occluded ones are squeezed out at the end.
    out.resize(std::size_t(rays));
    // The visibility rays are written in place too (sized once, no push_back per hit).
    m_visRays.resize(std::size_t(rays));
    m_visMax.resize(std::size_t(rays));
    std::size_t count = 0;
    for (int i = 0; i < rays; ++i) {
        const RayHit& h = m_hits[std::size_t(i)];
        if (!h.hit()) continue;
        if (!prepare(fr, m_angleDeg[std::size_t(i)], Ray{fr.originS, m_dirs[std::size_t(i)]}, h,
                     m_reflectance[std::size_t(h.objectIndex)], out[count], m_visRays[count], m_visMax[count]))
            continue;
        ++count;
    }
    m_visRays.resize(count);
    m_visMax.resize(count);
    m_visMin.assign(count, 0.0);
    occludedTowards(*m_scene, fr.camS, m_visRays, m_visMin, m_visMax, m_occluded, m_ws);
    std::size_t kept = 0;
    for (std::size_t k = 0; k < count; ++k) {
        if (m_occluded[k]) continue;
        if (kept != k) out[kept] = out[k];
        ++kept;
    }
    out.resize(kept);
    return hits;
}

}  // namespace qs::hw
