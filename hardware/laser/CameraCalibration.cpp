#include "hardware/laser/CameraCalibration.h"

#include "core/common/Error.h"

#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>

namespace qs::hw {

namespace {

cv::Mat toGrey(const cv::Mat& m) {
    cv::Mat g;
    if (m.channels() == 3) cv::cvtColor(m, g, cv::COLOR_BGR2GRAY);
    else if (m.channels() == 4) cv::cvtColor(m, g, cv::COLOR_BGRA2GRAY);
    else g = m;
    return g;
}

cv::Mat cameraMatrix(const CameraIntrinsics& k) {
    return (cv::Mat_<double>(3, 3) << k.fx, 0, k.cx, 0, k.fy, k.cy, 0, 0, 1);
}

cv::Mat distCoeffs(const CameraIntrinsics& k) { return (cv::Mat_<double>(1, 5) << k.k1, k.k2, k.p1, k.p2, k.k3); }

Eigen::Isometry3d toIsometry(const cv::Mat& rvec, const cv::Mat& tvec) {
    cv::Mat r;
    cv::Rodrigues(rvec, r);
    Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
    for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j) t.linear()(i, j) = r.at<double>(i, j);
        t.translation()[i] = tvec.at<double>(i);
    }
    return t;
}

}  // namespace

std::vector<cv::Point3f> chessboardObjectPoints(const ChessboardParams& p) {
    std::vector<cv::Point3f> pts;
    for (int y = 0; y < p.innerCornersY; ++y)
        for (int x = 0; x < p.innerCornersX; ++x) pts.emplace_back(float(x * p.squareMm), float(y * p.squareMm), 0.0f);
    return pts;
}

void ChessboardParams::validate(const std::string& owner) const {
    if (innerCornersX < 2 || innerCornersY < 2)
        throw InvalidArgument(owner + ": board needs >= 2 x 2 inner corners, got " + std::to_string(innerCornersX) + " x " +
                              std::to_string(innerCornersY));
    if (!(squareMm > 0.0)) throw InvalidArgument(owner + ": board.squareMm must be > 0, got " + std::to_string(squareMm));
}

bool findChessboard(const cv::Mat& image, const ChessboardParams& p, std::vector<cv::Point2f>& corners) {
    if (image.empty()) throw InvalidArgument("findChessboard: empty image");
    p.validate("ChessboardParams");
    // Candidates: the grey image, then (for colour images) the red channel, which carries the
    // board under the Ciclop's red-tinted light when the grey image has too little contrast.
    std::vector<cv::Mat> candidates{toGrey(image)};
    if (image.channels() >= 3) {
        cv::Mat red;
        cv::extractChannel(image, red, 2);
        candidates.push_back(red);
    }
    const cv::Size pattern(p.innerCornersX, p.innerCornersY);
    const int flags = cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE | (p.fastCheck ? cv::CALIB_CB_FAST_CHECK : 0);
    for (const cv::Mat& grey : candidates) {
        const int longSide = std::max(grey.cols, grey.rows);
        const double scale =
            (p.detectionMaxSidePx > 0 && longSide > p.detectionMaxSidePx) ? double(p.detectionMaxSidePx) / longSide : 1.0;
        bool found = false;
        if (scale < 1.0) {
            cv::Mat small;
            cv::resize(grey, small, cv::Size(), scale, scale, cv::INTER_AREA);
            found = cv::findChessboardCorners(small, pattern, corners, flags);
            if (found)
                for (auto& c : corners) c *= float(1.0 / scale);
        }
        if (!found) found = cv::findChessboardCorners(grey, pattern, corners, flags);
        if (!found) continue;
        cv::cornerSubPix(grey, corners, cv::Size(11, 11), cv::Size(-1, -1),
                         cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 50, 1e-4));
        return true;
    }
    return false;
}

std::vector<ChessboardView> loadChessboardViews(const std::vector<std::string>& paths) {
    std::vector<ChessboardView> v;
    for (const auto& p : paths) {
        cv::Mat m = cv::imread(p, cv::IMREAD_GRAYSCALE);
        if (m.empty()) throw FormatError(p, "", "cannot read image (missing file or not an image OpenCV can decode)");
        v.push_back({p, m});
    }
    return v;
}

CameraCalibrationResult calibrateCamera(const std::vector<ChessboardView>& views, const CameraCalibrationParams& params,
                                        ProgressSink* progress) {
    if (params.minViews < 3) throw InvalidArgument("CameraCalibrationParams::minViews must be >= 3");
    if (views.empty()) throw InvalidArgument("calibrateCamera: no views given");
    CameraCalibrationResult res;
    std::vector<std::vector<cv::Point2f>> imagePts;
    std::vector<std::vector<cv::Point3f>> objectPts;
    const auto obj = chessboardObjectPoints(params.board);
    cv::Size size;
    for (std::size_t i = 0; i < views.size(); ++i) {
        if (isCancelled(progress)) throw Error("calibrateCamera: cancelled");
        const auto& v = views[i];
        if (v.image.empty()) throw InvalidArgument("calibrateCamera: image '" + v.name + "' is empty or unreadable");
        if (size.area() == 0) size = v.image.size();
        if (v.image.size() != size)
            throw InvalidArgument("calibrateCamera: image '" + v.name + "' is " + std::to_string(v.image.cols) + "x" +
                                  std::to_string(v.image.rows) + ", the first was " + std::to_string(size.width) + "x" +
                                  std::to_string(size.height));
        std::vector<cv::Point2f> corners;
        if (findChessboard(v.image, params.board, corners)) {
            imagePts.push_back(corners);
            objectPts.push_back(obj);
            res.usedViews.push_back(v.name);
        } else {
            res.rejectedViews.push_back(v.name);
        }
        reportProgress(progress, 0.9 * double(i + 1) / double(views.size()), "finding chessboards");
    }
    if (int(imagePts.size()) < params.minViews) {
        std::string names;
        for (const auto& n : res.rejectedViews) names += (names.empty() ? "" : ", ") + n;
        throw InvalidArgument("calibrateCamera: chessboard (" + std::to_string(params.board.innerCornersX) + "x" +
                              std::to_string(params.board.innerCornersY) + " inner corners) found in only " +
                              std::to_string(imagePts.size()) + " of " + std::to_string(views.size()) + " images (need " +
                              std::to_string(params.minViews) + "); not found in: " + names);
    }
    reportProgress(progress, 0.9, "calibrating");
    cv::Mat K, dist;
    std::vector<cv::Mat> rvecs, tvecs;
    int flags = params.useK3 ? 0 : cv::CALIB_FIX_K3;
    res.rmsPx = cv::calibrateCamera(objectPts, imagePts, size, K, dist, rvecs, tvecs, flags);
    CameraIntrinsics& k = res.intrinsics;
    k.widthPx = size.width;
    k.heightPx = size.height;
    k.fx = K.at<double>(0, 0);
    k.fy = K.at<double>(1, 1);
    k.cx = K.at<double>(0, 2);
    k.cy = K.at<double>(1, 2);
    const double* d = dist.ptr<double>();
    k.k1 = d[0];
    k.k2 = d[1];
    k.p1 = d[2];
    k.p2 = d[3];
    k.k3 = dist.total() > 4 ? d[4] : 0.0;
    for (std::size_t i = 0; i < imagePts.size(); ++i) {
        std::vector<cv::Point2f> proj;
        cv::projectPoints(objectPts[i], rvecs[i], tvecs[i], K, dist, proj);
        double s = 0;
        for (std::size_t j = 0; j < proj.size(); ++j) {
            const cv::Point2f e = proj[j] - imagePts[i][j];
            s += e.dot(e);
        }
        res.perViewRmsPx.push_back(std::sqrt(s / double(proj.size())));
        res.boardPoses.push_back(toIsometry(rvecs[i], tvecs[i]));
    }
    reportProgress(progress, 1.0, "calibrating");
    return res;
}

bool chessboardPose(const cv::Mat& image, const CameraIntrinsics& k, const ChessboardParams& params,
                    Eigen::Isometry3d& boardToCamera, std::vector<cv::Point2f>* cornersOut) {
    std::vector<cv::Point2f> corners;
    if (!findChessboard(image, params, corners)) return false;
    cv::Mat rvec, tvec;
    if (!cv::solvePnP(chessboardObjectPoints(params), corners, cameraMatrix(k), distCoeffs(k), rvec, tvec)) return false;
    boardToCamera = toIsometry(rvec, tvec);
    if (cornersOut) *cornersOut = corners;
    return true;
}

}  // namespace qs::hw
