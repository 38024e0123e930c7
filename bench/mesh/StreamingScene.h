#pragma once
/// \file StreamingScene.h
/// The stream of bench_mesh's BM_StreamingPush2048* and of mesh_push_probe: 2400 lines of 2048
/// points (240 mm of the free-form part core/sim castingPart), 24 planted holes and 0.2 %
/// dropouts, so that gaps complete all along the stream.

#include "core/sim/ScanSimulator.h"

namespace qs::bench {

inline ScanPass makeStreamingScene() {
    SimSensorParams s;
    s.laserOriginMm = {0.0, 0.0, 300.0};
    s.fanMinDeg = -20.0;
    s.fanMaxDeg = 20.0;
    s.pointsPerLine = 2048;
    s.noiseSigmaMm = 0.01;
    s.dropoutProbability = 0.002;
    SimScanParams p;
    p.lines = 2400;
    p.stepMm = {0.0, 0.1, 0.0};
    p.startOffsetMm = {0.0, -120.0, 0.0};
    for (int i = 0; i < 24; ++i) {
        PlantedHole h;
        h.centerMm = {-60.0 + 5.0 * double(i), -115.0 + 10.0 * double(i), 0.0};
        h.normal = Eigen::Vector3d::UnitZ();
        h.radiusMm = 0.5 + 0.25 * double(i % 8);
        h.centerMm.z() = SyntheticSurface::castingPart().heightAt(h.centerMm.x(), h.centerMm.y());
        p.holes.push_back(h);
    }
    return simulateScan(SyntheticSurface::castingPart(), s, p);
}

}  // namespace qs::bench
