#include "core/common/Error.h"
#include "core/scene/PlaneShape.h"
#include "hardware/camera/CameraLineSensor.h"
#include "hardware/camera/FrameReplay.h"
#include "hardware/camera/UvcCamera.h"
#include "hardware/camera/V4l2Camera.h"
#include "hardware/sensorsim/StripeRenderer.h"

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <filesystem>
#include <chrono>
#include <fstream>

using namespace qs;
using namespace qs::hw;

namespace fs = std::filesystem;

namespace {

struct TempDir {
    fs::path path;
    explicit TempDir(const std::string& name) : path(fs::temp_directory_path() / ("qs_sensor_" + name)) {
        fs::remove_all(path);
        fs::create_directories(path);
    }
    ~TempDir() { fs::remove_all(path); }
};

}  // namespace

TEST(Camera, UvcReportsNoCameraFoundWithoutUsb) {
    // This machine has no USB bus: enumeration is empty and open() fails cleanly.
    std::vector<UvcDeviceInfo> devices;
    try {
        devices = UvcCamera::enumerate();
    } catch (const DeviceError& e) {
        GTEST_SKIP() << "libuvc cannot initialise here: " << e.what();
    }
    if (!devices.empty()) GTEST_SKIP() << "a UVC camera is attached";
    UvcCamera cam;
    try {
        cam.open();
        FAIL() << "expected DeviceError";
    } catch (const DeviceError& e) {
        EXPECT_NE(std::string(e.what()).find("no camera found"), std::string::npos) << e.what();
    }
    // The sensor built on it reports the same error from start() and stays stopped.
    SensorCalibration cal = SimSensorConfig::standard(0).truth;
    CameraLineSensor sensor(std::make_unique<UvcCamera>(), cal, ExtractionParams{});
    EXPECT_THROW(sensor.start(), DeviceError);
    EXPECT_EQ(sensor.status().state, SensorState::Stopped);
}

TEST(Camera, V4l2FallbackReportsNoCameraFound) {
    V4l2CameraConfig c;
    c.device = "/dev/video-does-not-exist";
    V4l2Camera cam(c);
    try {
        cam.open();
        FAIL();
    } catch (const DeviceError& e) {
        EXPECT_NE(std::string(e.what()).find("no camera found at /dev/video-does-not-exist"), std::string::npos) << e.what();
    }
}

TEST(Camera, DecodesRecordedMjpegAndYuyvFrames) {
    cv::Mat img(48, 64, CV_8UC3, cv::Scalar(20, 40, 200));
    std::vector<uchar> jpg;
    ASSERT_TRUE(cv::imencode(".jpg", img, jpg));
    const cv::Mat d = decodeUvcFrame(UvcFormat::Mjpeg, 64, 48, jpg.data(), jpg.size());
    ASSERT_EQ(d.size(), img.size());
    EXPECT_NEAR(d.at<cv::Vec3b>(10, 10)[2], 200, 4);
    // YUYV of a mid-grey: Y = 128, U = V = 128.
    std::vector<std::uint8_t> yuyv(64 * 48 * 2, 128);
    const cv::Mat g = decodeUvcFrame(UvcFormat::Yuyv, 64, 48, yuyv.data(), yuyv.size());
    EXPECT_NEAR(g.at<cv::Vec3b>(5, 5)[1], 128, 3);
    EXPECT_THROW(decodeUvcFrame(UvcFormat::Yuyv, 64, 48, yuyv.data(), yuyv.size() - 2), FormatError);
    std::vector<std::uint8_t> junk(100, 7);
    EXPECT_THROW(decodeUvcFrame(UvcFormat::Mjpeg, 64, 48, junk.data(), junk.size()), FormatError);
}

TEST(Camera, ReplayOfRenderedFramesGivesProfilesOnThePlane) {
    // Render laser-off + laser-on frames of a plane at three heights, write them as PNG, replay.
    TempDir dir("replay");
    SimSensorConfig cfg = SimSensorConfig::standard(0);
    std::mt19937_64 rng(3);
    const double heights[] = {0.0, 5.0, 10.0};
    for (int i = 0; i < 3; ++i) {
        auto scene = std::make_shared<Scene>();
        Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
        pose.translation().z() = heights[i];
        scene->add("table", std::make_shared<PlaneShape>(300.0, 300.0), pose);
        StripeRenderer r(scene, cfg.truth, cfg.image);
        cv::Mat on, off;
        r.renderBackground(off, rng);
        r.render({}, on, rng);
        char name[64];
        std::snprintf(name, sizeof name, "frame%02d_off.png", 2 * i);
        cv::imwrite((dir.path / name).string(), off);
        std::snprintf(name, sizeof name, "frame%02d_on.png", 2 * i + 1);
        cv::imwrite((dir.path / name).string(), on);
    }
    FrameReplayConfig rc;
    rc.path = dir.path.string();
    CameraLineSensor sensor(std::make_unique<FrameReplay>(rc), cfg.truth, cfg.extraction, 3);
    sensor.start();
    std::vector<LineProfile> got;
    while (auto p = sensor.waitProfile(10.0)) got.push_back(std::move(*p));
    sensor.stop();
    ASSERT_EQ(got.size(), 3u);
    EXPECT_EQ(sensor.status().message, "end of replay");
    EXPECT_EQ(sensor.status().framesCaptured, 6u);
    for (int i = 0; i < 3; ++i) {
        EXPECT_EQ(got[std::size_t(i)].sequence, 2 * i + 1);
        EXPECT_EQ(got[std::size_t(i)].sensorId, 3u);
        ASSERT_GT(got[std::size_t(i)].size(), 950u);
        double s2 = 0;
        const Scanline line = toScanline(got[std::size_t(i)], sensor.geometry(), cfg.truth.stage, {});
        for (const auto& q : line.points) s2 += std::pow(q.z() - heights[i], 2);
        EXPECT_LT(std::sqrt(s2 / double(line.size())), 0.05) << "height " << heights[i];
    }
}

TEST(Camera, ReplayErrorsNameTheFile) {
    TempDir dir("badreplay");
    FrameReplayConfig rc;
    rc.path = dir.path.string();
    FrameReplay empty(rc);
    EXPECT_THROW(empty.open(), FormatError);
    std::ofstream((dir.path / "frame00.png").string()) << "not a png";
    FrameReplay bad(rc);
    bad.open();
    CameraFrame f;
    try {
        bad.read(f, 0.0);
        FAIL();
    } catch (const FormatError& e) {
        EXPECT_NE(std::string(e.what()).find("frame00.png"), std::string::npos) << e.what();
    }
    // A sensor on a broken recording faults with the file named, it does not crash.
    CameraLineSensor sensor(std::make_unique<FrameReplay>(rc), SimSensorConfig::standard(0).truth, ExtractionParams{});
    sensor.start();
    EXPECT_FALSE(sensor.waitProfile(10.0).has_value());
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
    while (sensor.status().state == SensorState::Running && std::chrono::steady_clock::now() < deadline) std::this_thread::yield();
    EXPECT_EQ(sensor.status().state, SensorState::Faulted);
    EXPECT_NE(sensor.status().message.find("frame00.png"), std::string::npos) << sensor.status().message;
    rc.path = (dir.path / "nothing-here").string();
    FrameReplay missing(rc);
    EXPECT_THROW(missing.open(), FormatError);
    EXPECT_TRUE(FrameReplay::isLaserOffName("laser-background-0-255-255-8.png"));
    EXPECT_FALSE(FrameReplay::isLaserOffName("laser-0-255-255-8.png"));
}

TEST(Camera, RealTimeReplayStampsFramesOnTheSteadyClockAtTheirFrameTimes) {
    // As a device (DEVICES.json), a replay must stamp frames like a camera: a scan session takes
    // the first profile exposed after the stage settled, and index timestamps (0, 0.02, ...)
    // never are, so every capture of a replay scan timed out.
    TempDir dir("realtime_replay");
    for (int k = 0; k < 3; ++k) {
        std::ofstream f((dir.path / ("frame" + std::to_string(k) + ".pgm")).string(), std::ios::binary);
        f << "P5\n8 6\n255\n" << std::string(48, char(10 * k));  // Netpbm, as ffmpeg/v4l2 tools write
    }
    FrameReplayConfig rc;
    rc.path = dir.path.string();
    rc.framePeriodS = 0.02;
    rc.realTime = true;
    FrameReplay replay(rc);
    replay.open();
    ASSERT_EQ(replay.files().size(), 3u);
    auto now = [] { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); };
    const double t0 = now();
    CameraFrame f;
    double first = 0.0;
    for (int k = 0; k < 3; ++k) {
        ASSERT_TRUE(replay.read(f, 1.0));
        const double after = now();
        EXPECT_LE(f.timestampS, after);  // delivered at (or after) its frame time, never before
        if (k == 0) first = f.timestampS;
        // Stamped at the frame time: one period apart, however long the decoding took.
        EXPECT_NEAR(f.timestampS, first + 0.02 * k, 1e-6);
        EXPECT_EQ(f.image.cols, 8);
    }
    EXPECT_GE(first, t0);
    EXPECT_FALSE(replay.read(f, 1.0));
    EXPECT_TRUE(replay.atEnd());
}
