#include "core/device/SensorGeometry.h"

namespace qs {

void toScanlineInto(const LineProfile& profile, const SensorGeometry& geometry, const StageKinematics& stage,
                    const StagePose& pose, Scanline& line) {
    const Eigen::Isometry3d m2s = stage.machineToStage(pose);
    line.id = profile.sequence;
    line.timestampS = profile.timestampS;
    line.sensorId = profile.sensorId;
    line.stagePose = pose;
    line.laserOrigin = m2s * geometry.laserOrigin;
    line.fanDirection = (m2s.linear() * geometry.fanDirection).normalized();
    line.planeNormal = (m2s.linear() * geometry.planeNormal).normalized();
    const std::size_t n = profile.points.size();
    line.points.resize(n);
    line.quality.resize(n);
    const Eigen::Vector3d lat = geometry.lateral();
    for (std::size_t i = 0; i < n; ++i) {
        const ProfilePoint& p = profile.points[i];
        const Eigen::Vector3d m = geometry.laserOrigin + double(p.lateralMm) * lat + double(p.depthMm) * geometry.fanDirection;
        line.points[i] = (m2s * m).cast<float>();
        line.quality[i] = p.quality;
    }
}

Scanline toScanline(const LineProfile& profile, const SensorGeometry& geometry,
                    const StageKinematics& stage, const StagePose& pose) {
    Scanline line;
    toScanlineInto(profile, geometry, stage, pose, line);
    return line;
}

}  // namespace qs
