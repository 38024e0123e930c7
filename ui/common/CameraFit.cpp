// CameraFit: see CameraFit.h.
#include "ui/common/CameraFit.h"

#include <vtkCamera.h>
#include <vtkRenderer.h>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>

namespace qs::ui {

void fitCameraToBounds(vtkRenderer* renderer, const double bounds[6], double fill) {
    if (!renderer || !(bounds[0] <= bounds[1] && bounds[2] <= bounds[3] && bounds[4] <= bounds[5])) return;
    fill = std::clamp(fill, 0.05, 1.0);
    // VTK's fit first: focal point at the centre, the view angle and direction kept.
    renderer->ResetCamera(bounds[0], bounds[1], bounds[2], bounds[3], bounds[4], bounds[5]);
    vtkCamera* cam = renderer->GetActiveCamera();
    Eigen::Vector3d focal, dop, up;
    cam->GetFocalPoint(focal.data());
    cam->GetDirectionOfProjection(dop.data());
    cam->GetViewUp(up.data());
    const Eigen::Vector3d right = dop.cross(up).normalized();
    up = right.cross(dop).normalized();
    double aspect = renderer->GetTiledAspectRatio();  // width / height of the viewport
    if (!(aspect > 0) || !std::isfinite(aspect)) aspect = 1.0;
    // The corners in the camera's frame around the focal point: x right, y up, depth along dop.
    double needX = 0, needY = 0;  // parallel: half-extents to show
    double distance = 0;          // perspective: the smallest camera distance that shows them all
    const double ty = std::tan(0.5 * cam->GetViewAngle() * M_PI / 180.0), tx = ty * aspect;
    double nearest = 0;  // the corner depth closest to the camera (most negative)
    for (int i = 0; i < 8; ++i) {
        const Eigen::Vector3d c(bounds[i & 1], bounds[2 + ((i >> 1) & 1)], bounds[4 + ((i >> 2) & 1)]);
        const Eigen::Vector3d rel = c - focal;
        const double x = std::fabs(rel.dot(right)), y = std::fabs(rel.dot(up)), depth = rel.dot(dop);
        needX = std::max(needX, x);
        needY = std::max(needY, y);
        nearest = std::min(nearest, depth);
        // The corner at view depth distance + depth must satisfy x <= fill tx (distance + depth).
        distance = std::max({distance, x / (fill * tx) - depth, y / (fill * ty) - depth});
    }
    if (cam->GetParallelProjection()) {
        const double scale = std::max(needY, needX / aspect) / fill;
        if (scale > 0) cam->SetParallelScale(scale);
    } else {
        // Never inside the box (and never closer than VTK's near-plane needs).
        const double extent = std::max({needX, needY, -nearest, 1e-9});
        distance = std::max(distance, -nearest + 0.05 * extent);
        if (distance > 0 && std::isfinite(distance)) {
            const Eigen::Vector3d pos = focal - distance * dop;
            cam->SetPosition(pos.data());
        }
    }
    renderer->ResetCameraClippingRange(bounds[0], bounds[1], bounds[2], bounds[3], bounds[4], bounds[5]);
}

}  // namespace qs::ui
