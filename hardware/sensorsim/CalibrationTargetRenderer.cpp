#include "hardware/sensorsim/CalibrationTargetRenderer.h"

#include "core/common/Error.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

namespace qs::hw {

namespace {
constexpr double kPi = 3.14159265358979323846;
}  // namespace

void CalibrationTargetParams::validate() const {
    auto bad = [](const std::string& m) { throw InvalidArgument("CalibrationTargetParams: " + m); };
    board.validate("CalibrationTargetParams");
    if (!(marginMm >= 0.0)) bad("marginMm must be >= 0, got " + std::to_string(marginMm));
    if (supersampling < 1 || supersampling > 16) bad("supersampling must be in [1, 16], got " + std::to_string(supersampling));
    if (!(blurSigmaPx >= 0.0)) bad("blurSigmaPx must be >= 0, got " + std::to_string(blurSigmaPx));
    if (!(noiseSigma >= 0.0)) bad("noiseSigma must be >= 0, got " + std::to_string(noiseSigma));
    if (!(vignetting >= 0.0 && vignetting < 1.0)) bad("vignetting must be in [0, 1), got " + std::to_string(vignetting));
    if (!(stripeSigmaPx > 0.0)) bad("stripeSigmaPx must be > 0, got " + std::to_string(stripeSigmaPx));
    if (!(stripePeak >= 0.0 && stripeOnBlack >= 0.0)) bad("stripePeak and stripeOnBlack must be >= 0");
}

CalibrationTargetRenderer::CalibrationTargetRenderer(const SensorCalibration& truth, const CalibrationTargetParams& params)
    : m_truth(truth), m_params(params) {
    m_params.validate();
    const CameraIntrinsics& K = m_truth.intrinsics;
    K.validate();
    m_cornerRays.create(K.heightPx + 1, K.widthPx + 1, CV_64FC2);
    for (int i = 0; i <= K.heightPx; ++i) {
        cv::Vec2d* row = m_cornerRays.ptr<cv::Vec2d>(i);
        for (int j = 0; j <= K.widthPx; ++j) {
            const Eigen::Vector2d xy = K.normalize(j - 0.5, i - 0.5);
            row[j] = cv::Vec2d(xy.x(), xy.y());
        }
    }
}

Eigen::Vector3d CalibrationTargetRenderer::boardCentre() const {
    const ChessboardParams& b = m_params.board;
    return {0.5 * (b.innerCornersX - 1) * b.squareMm, 0.5 * (b.innerCornersY - 1) * b.squareMm, 0.0};
}

std::vector<Eigen::Vector2d> CalibrationTargetRenderer::projectCorners(const Eigen::Isometry3d& boardToCamera) const {
    std::vector<Eigen::Vector2d> out;
    for (const cv::Point3f& p : chessboardObjectPoints(m_params.board))
        out.push_back(m_truth.intrinsics.project(boardToCamera * Eigen::Vector3d(p.x, p.y, p.z)));
    return out;
}

bool CalibrationTargetRenderer::fullyVisible(const Eigen::Isometry3d& boardToCamera, double borderPx) const {
    const ChessboardParams& b = m_params.board;
    const CameraIntrinsics& K = m_truth.intrinsics;
    const Eigen::Vector3d n = boardToCamera.linear().col(2);
    if (std::fabs(n.dot(boardToCamera.translation().normalized())) < 0.2) return false;  // too oblique
    const double x0 = -b.squareMm - m_params.marginMm, x1 = b.innerCornersX * b.squareMm + m_params.marginMm;
    const double y0 = -b.squareMm - m_params.marginMm, y1 = b.innerCornersY * b.squareMm + m_params.marginMm;
    // The outline's edges, sampled (distortion bends them), must lie inside the image.
    for (int k = 0; k <= 20; ++k) {
        const double s = k / 20.0;
        for (const Eigen::Vector3d& p : {Eigen::Vector3d(x0 + s * (x1 - x0), y0, 0), Eigen::Vector3d(x0 + s * (x1 - x0), y1, 0),
                                         Eigen::Vector3d(x0, y0 + s * (y1 - y0), 0), Eigen::Vector3d(x1, y0 + s * (y1 - y0), 0)}) {
            const Eigen::Vector3d c = boardToCamera * p;
            if (!(c.z() > 1.0)) return false;
            const Eigen::Vector2d px = K.project(c);
            if (!(px.x() >= borderPx && px.y() >= borderPx && px.x() <= K.widthPx - 1 - borderPx && px.y() <= K.heightPx - 1 - borderPx))
                return false;
        }
    }
    return true;
}

bool CalibrationTargetRenderer::laserLightsBoard(const Eigen::Isometry3d& boardToCamera) const {
    const Eigen::Vector3d n = boardToCamera.linear().col(2);
    const Eigen::Vector3d t = boardToCamera.translation();
    const double camSide = n.dot(-t);
    const double laserSide = n.dot(m_truth.laserOriginCameraMm - t);
    return camSide * laserSide > 0.0;
}

cv::Mat CalibrationTargetRenderer::render(const Eigen::Isometry3d& boardToCamera, bool laserOn, std::mt19937_64& rng) const {
    const CameraIntrinsics& K = m_truth.intrinsics;
    const CalibrationTargetParams& P = m_params;
    const ChessboardParams& b = P.board;
    const int w = K.widthPx, h = K.heightPx, ss = P.supersampling;
    // Board frame from the camera ray (x, y, 1): q = R^T dir, t = d / q.z, board = t q - R^T T.
    const Eigen::Matrix3d rt = boardToCamera.linear().transpose();
    const Eigen::Vector3d rtT = rt * boardToCamera.translation();
    const double dBoard = rtT.z();
    const double sq = b.squareMm;
    const double x0 = -sq - P.marginMm, x1 = b.innerCornersX * sq + P.marginMm;
    const double y0 = -sq - P.marginMm, y1 = b.innerCornersY * sq + P.marginMm;
    const int nSqX = b.innerCornersX + 1, nSqY = b.innerCornersY + 1;
    // Laser: signed plane distance of a board point t * dir is t * (nL . dir) - dL.
    const LaserPlane& L = m_truth.laserPlaneCamera;
    const bool stripe = laserOn && P.stripePeak > 0.0 && laserLightsBoard(boardToCamera);
    const Eigen::Vector3d fanDir = m_truth.fanDirectionCamera.normalized();
    const Eigen::Vector3d fanSide = L.normal.cross(fanDir).normalized();
    const double fanMin = std::min(m_truth.fanMinDeg, m_truth.fanMaxDeg), fanMax = std::max(m_truth.fanMinDeg, m_truth.fanMaxDeg);
    const double inv2s2 = 1.0 / (2.0 * P.stripeSigmaPx * P.stripeSigmaPx);
    const double stripeReachPx = 5.0 * P.stripeSigmaPx;

    cv::Mat grey(h, w, CV_32F), laser(h, w, CV_32F, cv::Scalar(0.0f));
    const double invN = 1.0 / double(ss * ss);
    auto planeDist = [&](const cv::Vec2d& r, double& dist) {
        const Eigen::Vector3d dir(r[0], r[1], 1.0);
        const double qz = rt.row(2).dot(dir);
        if (std::fabs(qz) < 1e-12) return false;
        const double t = dBoard / qz;
        if (!(t > 0.0)) return false;
        dist = t * L.normal.dot(dir) - L.distanceMm;
        return true;
    };
    for (int v = 0; v < h; ++v) {
        const cv::Vec2d* r0 = m_cornerRays.ptr<cv::Vec2d>(v);
        const cv::Vec2d* r1 = m_cornerRays.ptr<cv::Vec2d>(v + 1);
        float* go = grey.ptr<float>(v);
        float* lo = laser.ptr<float>(v);
        for (int u = 0; u < w; ++u) {
            const cv::Vec2d a = r0[u], bq = r0[u + 1], c = r1[u], d = r1[u + 1];
            // Stripe: the pixel's mm-per-px gradient of the plane distance (from its corners).
            bool pixelStripe = false;
            double gradMmPerPx = 0.0;
            if (stripe) {
                double s00, s10, s01, s11;
                if (planeDist(a, s00) && planeDist(bq, s10) && planeDist(c, s01) && planeDist(d, s11)) {
                    const double gx = 0.5 * (s10 - s00 + s11 - s01), gy = 0.5 * (s01 - s00 + s11 - s10);
                    gradMmPerPx = std::sqrt(gx * gx + gy * gy);
                    const double mid = 0.25 * (s00 + s10 + s01 + s11);
                    pixelStripe = gradMmPerPx > 0.0 && std::fabs(mid) < (stripeReachPx + 1.0) * gradMmPerPx;
                }
            }
            double sumGrey = 0.0, sumLaser = 0.0;
            for (int sy = 0; sy < ss; ++sy) {
                const double fy = (sy + 0.5) / ss;
                for (int sx = 0; sx < ss; ++sx) {
                    const double fx = (sx + 0.5) / ss;
                    const double rx = (1 - fy) * ((1 - fx) * a[0] + fx * bq[0]) + fy * ((1 - fx) * c[0] + fx * d[0]);
                    const double ry = (1 - fy) * ((1 - fx) * a[1] + fx * bq[1]) + fy * ((1 - fx) * c[1] + fx * d[1]);
                    const Eigen::Vector3d dir(rx, ry, 1.0);
                    const Eigen::Vector3d q = rt * dir;
                    const double t = std::fabs(q.z()) < 1e-12 ? -1.0 : dBoard / q.z();
                    if (!(t > 0.0)) {
                        sumGrey += P.backgroundLevel;
                        continue;
                    }
                    const double bx = t * q.x() - rtT.x(), by = t * q.y() - rtT.y();
                    if (bx < x0 || bx > x1 || by < y0 || by > y1) {
                        sumGrey += P.backgroundLevel;
                        continue;
                    }
                    const int ix = int(std::floor(bx / sq)) + 1, iy = int(std::floor(by / sq)) + 1;
                    const bool onSquares = ix >= 0 && ix < nSqX && iy >= 0 && iy < nSqY;
                    const bool black = onSquares && ((ix + iy) % 2 == 0);
                    sumGrey += black ? P.blackLevel : P.whiteLevel;
                    if (pixelStripe) {
                        const double dist = t * L.normal.dot(dir) - L.distanceMm;
                        const double dPx = dist / gradMmPerPx;
                        if (std::fabs(dPx) > stripeReachPx) continue;
                        const Eigen::Vector3d wv = t * dir - m_truth.laserOriginCameraMm;
                        const double angDeg = std::atan2(wv.dot(fanSide), wv.dot(fanDir)) * 180.0 / kPi;
                        if (angDeg < fanMin || angDeg > fanMax) continue;
                        sumLaser += P.stripePeak * (black ? P.stripeOnBlack : 1.0) * std::exp(-dPx * dPx * inv2s2);
                    }
                }
            }
            go[u] = float(sumGrey * invN);
            lo[u] = float(sumLaser * invN);
        }
    }
    if (P.blurSigmaPx > 0.0) {
        cv::GaussianBlur(grey, grey, cv::Size(0, 0), P.blurSigmaPx);
        if (stripe) cv::GaussianBlur(laser, laser, cv::Size(0, 0), P.blurSigmaPx);
    }
    cv::Mat noise;
    if (P.noiseSigma > 0.0) {
        noise.create(h, w, CV_32FC3);
        cv::RNG cvRng(rng());
        cvRng.fill(noise, cv::RNG::NORMAL, cv::Scalar::all(0.0), cv::Scalar::all(P.noiseSigma));
    }
    const double r2max = std::max({K.cx * K.cx + K.cy * K.cy, (w - 1 - K.cx) * (w - 1 - K.cx) + K.cy * K.cy,
                                   K.cx * K.cx + (h - 1 - K.cy) * (h - 1 - K.cy),
                                   (w - 1 - K.cx) * (w - 1 - K.cx) + (h - 1 - K.cy) * (h - 1 - K.cy)});
    cv::Mat bgr(h, w, CV_8UC3);
    for (int v = 0; v < h; ++v) {
        const float* g = grey.ptr<float>(v);
        const float* l = laser.ptr<float>(v);
        const float* nz = noise.empty() ? nullptr : noise.ptr<float>(v);
        std::uint8_t* o = bgr.ptr<std::uint8_t>(v);
        const double dv = v - K.cy;
        for (int u = 0; u < w; ++u) {
            const double du = u - K.cx;
            const float vig = float(1.0 - P.vignetting * (du * du + dv * dv) / r2max);
            const float light = g[u] * vig, las = l[u] * vig;
            o[3 * u] = cv::saturate_cast<std::uint8_t>(0.9f * light + (nz ? nz[3 * u] : 0.0f));
            o[3 * u + 1] = cv::saturate_cast<std::uint8_t>(light + 0.1f * las + (nz ? nz[3 * u + 1] : 0.0f));
            o[3 * u + 2] = cv::saturate_cast<std::uint8_t>(0.8f * light + las + (nz ? nz[3 * u + 2] : 0.0f));
        }
    }
    return bgr;
}

std::vector<ChessboardView> CalibrationTargetRenderer::chessboardViews(const std::vector<Eigen::Isometry3d>& poses,
                                                                       std::uint64_t seed) const {
    std::mt19937_64 rng(seed);
    std::vector<ChessboardView> out;
    for (std::size_t i = 0; i < poses.size(); ++i) {
        char name[32];
        std::snprintf(name, sizeof name, "sim-board-%02zu", i);
        out.push_back({name, render(poses[i], false, rng)});
    }
    return out;
}

std::vector<LaserBoardView> CalibrationTargetRenderer::laserViews(const std::vector<Eigen::Isometry3d>& poses,
                                                                  std::uint64_t seed) const {
    std::mt19937_64 rng(seed);
    std::vector<LaserBoardView> out;
    for (std::size_t i = 0; i < poses.size(); ++i) {
        char name[32];
        std::snprintf(name, sizeof name, "sim-laser-%02zu", i);
        LaserBoardView v;
        v.name = name;
        v.laserOn = render(poses[i], true, rng);
        v.laserOff = render(poses[i], false, rng);
        out.push_back(std::move(v));
    }
    return out;
}

}  // namespace qs::hw
