#include "hardware/laser/BoardTargetTracker.h"

#include "core/common/Error.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

namespace qs::hw {

namespace {

std::string patternName(const ChessboardParams& b) {
    char s[64];
    std::snprintf(s, sizeof s, "%d x %d inner corners, %g mm", b.innerCornersX, b.innerCornersY, b.squareMm);
    return s;
}

}  // namespace

void BoardTargetParams::validate() const {
    auto bad = [](const std::string& m) { throw InvalidArgument("BoardTargetParams: " + m); };
    board.validate("BoardTargetParams");
    if (!(maxReprojectionRmsPx > 0.0)) bad("maxReprojectionRmsPx must be > 0, got " + std::to_string(maxReprojectionRmsPx));
    if (pointOnBoardMm && !pointOnBoardMm->allFinite()) bad("pointOnBoardMm is not finite");
}

Eigen::Vector3d BoardTargetParams::trackedPoint() const {
    if (pointOnBoardMm) return *pointOnBoardMm;
    return {0.5 * (board.innerCornersX - 1) * board.squareMm, 0.5 * (board.innerCornersY - 1) * board.squareMm, 0.0};
}

BoardTargetObservation observeBoardTarget(const BoardTargetView& view, const CameraIntrinsics& intrinsics,
                                          const Eigen::Isometry3d& cameraToMachine, const BoardTargetParams& params) {
    params.validate();
    intrinsics.validate();
    if (view.image.empty()) throw InvalidArgument("board target: the image of view '" + view.name + "' is empty");
    if (view.image.cols != intrinsics.widthPx || view.image.rows != intrinsics.heightPx)
        throw InvalidArgument("board target: the image of view '" + view.name + "' is " + std::to_string(view.image.cols) + " x " +
                              std::to_string(view.image.rows) + " px, the camera intrinsics are for " +
                              std::to_string(intrinsics.widthPx) + " x " + std::to_string(intrinsics.heightPx) + " px");
    BoardTargetObservation o;
    o.name = view.name;
    std::vector<cv::Point2f> corners;
    if (!chessboardPose(view.image, intrinsics, params.board, o.boardToCamera, &corners)) {
        o.message = "view '" + view.name + "': chessboard (" + patternName(params.board) + ") not found in the image";
        return o;
    }
    const std::vector<cv::Point3f> object = chessboardObjectPoints(params.board);
    double s2 = 0.0;
    for (std::size_t i = 0; i < object.size(); ++i) {
        const Eigen::Vector2d p = intrinsics.project(o.boardToCamera * Eigen::Vector3d(object[i].x, object[i].y, object[i].z));
        s2 += (p - Eigen::Vector2d(corners[i].x, corners[i].y)).squaredNorm();
    }
    o.corners = int(object.size());
    o.reprojectionRmsPx = std::sqrt(s2 / double(object.size()));
    if (!(o.reprojectionRmsPx <= params.maxReprojectionRmsPx)) {
        o.message = "view '" + view.name + "': chessboard found, but its reprojection rms " + std::to_string(o.reprojectionRmsPx) +
                    " px exceeds " + std::to_string(params.maxReprojectionRmsPx) + " px (wrong intrinsics, blur or a misdetected corner)";
        return o;
    }
    o.boardToMachine = cameraToMachine * o.boardToCamera;
    o.pointCameraMm = o.boardToCamera * params.trackedPoint();
    o.pointMachineMm = cameraToMachine * o.pointCameraMm;
    o.found = true;
    char m[128];
    std::snprintf(m, sizeof m, "board at %.3f %.3f %.3f mm (machine), rms %.3f px", o.pointMachineMm.x(), o.pointMachineMm.y(),
                  o.pointMachineMm.z(), o.reprojectionRmsPx);
    o.message = "view '" + view.name + "': " + m;
    return o;
}

BoardTargetTrack trackBoardTarget(const std::vector<BoardTargetView>& views, const CameraIntrinsics& intrinsics,
                                  const Eigen::Isometry3d& cameraToMachine, const BoardTargetParams& params, ProgressSink* progress) {
    BoardTargetTrack t;
    for (std::size_t i = 0; i < views.size(); ++i) {
        if (isCancelled(progress)) throw Error("board target: cancelled");
        t.observations.push_back(observeBoardTarget(views[i], intrinsics, cameraToMachine, params));
        const BoardTargetObservation& o = t.observations.back();
        if (o.found) t.worstRmsPx = std::max(t.worstRmsPx, o.reprojectionRmsPx);
        else t.notFound.push_back(o.name);
        reportProgress(progress, double(i + 1) / double(views.size()), "tracking the board");
    }
    return t;
}

}  // namespace qs::hw
