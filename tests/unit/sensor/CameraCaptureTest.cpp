// CameraLineSensor's calibration captures without USB: a test camera (a FrameSource) plays the
// recorded Ciclop laser-on / laser-off frames of tests/data according to a laser switch, with
// a frame of latency as a real camera has; captureLaserPair must return the laser-on frame and
// the laser-off frame of the pose, and nextFrame must fail naming the camera when there is no
// frame to give.
#include "hardware/camera/CameraLineSensor.h"
#include "hardware/sensorsim/SimSensorConfig.h"

#include "core/common/Error.h"

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <atomic>
#include <chrono>
#include <deque>
#include <memory>
#include <thread>

namespace qs::hw {
namespace {

const std::string kPatternDir = std::string(QS_TEST_DATA_DIR) + "/laser_images/ciclop_pattern/";

// Shows the recorded laser-on frame while the switch is on, the laser-off frame otherwise; a
// frame shows the switch as it was `latency` reads earlier (exposure + the camera's queue).
// Live-camera style: every frame is reported laser-on. `deliver = false`: no frames at all.
class SwitchedLaserCamera : public FrameSource {
public:
    SwitchedLaserCamera(cv::Mat on, cv::Mat off, std::shared_ptr<std::atomic<bool>> laser, int latency, bool deliver = true)
        : m_on(std::move(on)), m_off(std::move(off)), m_laser(std::move(laser)), m_latency(latency), m_deliver(deliver) {}
    void open() override { m_history.assign(std::size_t(m_latency), m_laser->load()); }
    void close() override {}
    bool read(CameraFrame& f, double timeoutS) override {
        if (!m_deliver) {
            // A camera that never answers: the read times out (no busy loop).
            std::this_thread::sleep_for(std::chrono::duration<double>(std::min(timeoutS, 0.05)));
            return false;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(5));  // the camera's frame period
        m_history.push_back(m_laser->load());
        const bool shown = m_history.front();
        m_history.pop_front();
        f.image = shown ? m_on : m_off;
        f.laserOn = true;
        f.sequence = m_sequence++;
        f.timestampS = 0.005 * double(f.sequence);
        return true;
    }
    std::string name() const override { return "test:switched-laser"; }

private:
    cv::Mat m_on, m_off;
    std::shared_ptr<std::atomic<bool>> m_laser;
    int m_latency;
    bool m_deliver;
    std::deque<bool> m_history;
    std::int64_t m_sequence = 0;
};

SensorCalibration portraitCalibration() {
    SensorCalibration c = SimSensorConfig::standard(0).truth;
    c.intrinsics.widthPx = 960;
    c.intrinsics.heightPx = 1280;
    c.intrinsics.cx = 479.5;
    c.intrinsics.cy = 639.5;
    return c;
}

bool same(const cv::Mat& a, const cv::Mat& b) { return a.size() == b.size() && a.type() == b.type() && cv::norm(a, b, cv::NORM_INF) == 0.0; }

TEST(CameraCapture, LaserPairHoldsTheLaserOnAndTheLaserOffFrameOfThePose) {
    const cv::Mat on = cv::imread(kPatternDir + "laser-0-255-255-8.png", cv::IMREAD_COLOR);
    const cv::Mat off = cv::imread(kPatternDir + "laser-background-0-255-255-8.png", cv::IMREAD_COLOR);
    ASSERT_FALSE(on.empty());
    ASSERT_FALSE(off.empty());
    ASSERT_FALSE(same(on, off));
    auto laser = std::make_shared<std::atomic<bool>>(false);
    CameraLineSensor sensor(std::make_unique<SwitchedLaserCamera>(on, off, laser, 1), portraitCalibration(), ExtractionParams{});
    sensor.start();
    std::vector<bool> switched;
    for (int pose = 0; pose < 3; ++pose) {
        const CameraLineSensor::LaserFramePair pair = sensor.captureLaserPair(
            [&](bool v) {
                laser->store(v);
                switched.push_back(v);
            },
            5.0, 2);
        EXPECT_TRUE(pair.laserOn.laserOn);
        EXPECT_FALSE(pair.laserOff.laserOn);
        EXPECT_TRUE(same(pair.laserOn.image, on)) << "pose " << pose;
        EXPECT_TRUE(same(pair.laserOff.image, off)) << "pose " << pose;
        EXPECT_LT(pair.laserOn.sequence, pair.laserOff.sequence);
    }
    EXPECT_EQ(switched, (std::vector<bool>{true, false, true, false, true, false}));
    EXPECT_FALSE(laser->load()) << "the laser is left off";
    // nextFrame alone: a later frame than the one before, a private copy.
    const CameraFrame a = sensor.nextFrame(5.0, 0);
    const CameraFrame b = sensor.nextFrame(5.0, 3);
    EXPECT_GE(b.sequence, a.sequence + 4);
    EXPECT_NE(a.image.data, b.image.data);
    EXPECT_THROW(sensor.nextFrame(1.0, -1), InvalidArgument);
    sensor.stop();
    // Stopped: the capture says which camera and what to do.
    try {
        sensor.nextFrame(1.0);
        FAIL() << "expected DeviceError";
    } catch (const DeviceError& e) {
        const std::string m = e.what();
        EXPECT_NE(m.find("test:switched-laser"), std::string::npos) << m;
        EXPECT_NE(m.find("not streaming"), std::string::npos) << m;
    }
}

TEST(CameraCapture, ACameraWithoutFramesTimesOutNamingIt) {
    auto laser = std::make_shared<std::atomic<bool>>(false);
    cv::Mat grey(1280, 960, CV_8UC3, cv::Scalar::all(40));
    CameraLineSensor sensor(std::make_unique<SwitchedLaserCamera>(grey, grey, laser, 0, false), portraitCalibration(), ExtractionParams{});
    sensor.start();
    int calls = 0;
    try {
        sensor.captureLaserPair([&](bool v) {
                laser->store(v);
                ++calls;
            }, 0.3, 1);
        FAIL() << "expected DeviceError";
    } catch (const DeviceError& e) {
        const std::string m = e.what();
        EXPECT_NE(m.find("test:switched-laser"), std::string::npos) << m;
        EXPECT_NE(m.find("no frame within"), std::string::npos) << m;
    }
    EXPECT_EQ(calls, 2) << "gave up after the laser-on frame did not come, and switched the laser off again";
    EXPECT_FALSE(laser->load());
    // A failing laser switch propagates its error.
    EXPECT_THROW(sensor.captureLaserPair([](bool) { throw DeviceError("stage: output laser: link lost"); }, 0.3), DeviceError);
    sensor.stop();
}

}  // namespace
}  // namespace qs::hw
