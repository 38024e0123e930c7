#include "hardware/camera/CameraLineSensor.h"

#include "core/common/Error.h"
#include "hardware/camera/CameraFrame.h"
#include "hardware/laser/Triangulator.h"

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <mutex>

namespace qs::hw {

struct CameraLineSensor::Impl {
    Impl(std::unique_ptr<FrameSource> s, const SensorCalibration& c, const ExtractionParams& e, std::uint32_t id)
        : source(std::move(s)), calibration(c), extractor(e), triangulator(c), sensorId(id) {}
    std::unique_ptr<FrameSource> source;
    SensorCalibration calibration;
    LineExtractor extractor;
    Triangulator triangulator;
    std::uint32_t sensorId;
    cv::Mat background;
    std::mutex latestMutex;
    std::optional<CameraImage> latest;
    double latestTimeS = -1.0;
    // nextFrame(): frames read so far, the open requests, and the last frame copied for them.
    std::mutex grabMutex;
    std::condition_variable grabCv;
    std::uint64_t framesRead = 0;
    int grabRequests = 0;
    CameraFrame grabbed;
    std::uint64_t grabbedIndex = 0;
    bool threadEnded = false;

    // Counts a frame and, while someone waits in nextFrame(), copies it for them.
    void offer(const CameraFrame& frame) {
        {
            std::lock_guard<std::mutex> lock(grabMutex);
            ++framesRead;
            if (grabRequests == 0) return;
            grabbed.image = frame.image.clone();
            grabbed.timestampS = frame.timestampS;
            grabbed.sequence = frame.sequence;
            grabbed.laserOn = frame.laserOn;
            grabbed.name = frame.name;
            grabbedIndex = framesRead;
        }
        grabCv.notify_all();
    }
    void ended() {
        {
            std::lock_guard<std::mutex> lock(grabMutex);
            threadEnded = true;
        }
        grabCv.notify_all();
    }

    // Keeps a display copy of a laser-on frame, at most every 0.1 s (a copy costs a frame's memory).
    void keep(const CameraFrame& frame, const ExtractionResult& stripe, const LineProfile& profile) {
        {
            std::lock_guard<std::mutex> lock(latestMutex);
            if (latest && frame.timestampS >= latestTimeS && frame.timestampS - latestTimeS < 0.1) return;
        }
        CameraImage img;
        cv::Mat grey;
        if (frame.image.channels() == 3) cv::extractChannel(frame.image, grey, 2);
        else grey = frame.image;
        if (grey.depth() != CV_8U) return;
        img.width = grey.cols;
        img.height = grey.rows;
        img.pixels.resize(std::size_t(img.width) * std::size_t(img.height));
        for (int v = 0; v < img.height; ++v)
            std::copy_n(grey.ptr<std::uint8_t>(v), img.width, img.pixels.data() + std::size_t(v) * std::size_t(img.width));
        img.laserOn = frame.laserOn;
        for (const StripePoint& p : stripe.points) img.line.push_back({p.u, p.v});
        img.profile = profile;
        img.timestampS = frame.timestampS;
        std::lock_guard<std::mutex> lock(latestMutex);
        latest = std::move(img);
        latestTimeS = frame.timestampS;
    }
};

CameraLineSensor::CameraLineSensor(std::unique_ptr<FrameSource> source, const SensorCalibration& calibration,
                                   const ExtractionParams& extraction, std::uint32_t sensorId) {
    if (!source) throw InvalidArgument("CameraLineSensor: frame source is null");
    m_impl = std::make_unique<Impl>(std::move(source), calibration, extraction, sensorId);
}

CameraLineSensor::~CameraLineSensor() { stop(); }

std::string CameraLineSensor::name() const { return m_impl->source->name(); }

SensorModel CameraLineSensor::model() const {
    SensorModel m;
    m.name = name();
    m.fanMinDeg = m_impl->calibration.fanMinDeg;
    m.fanMaxDeg = m_impl->calibration.fanMaxDeg;
    const auto& k = m_impl->calibration.intrinsics;
    m.nominalPointsPerLine = m_impl->extractor.params().direction == ScanDirection::PerColumn ? k.widthPx : k.heightPx;
    return m;
}

SensorGeometry CameraLineSensor::geometry() const { return m_impl->triangulator.geometry(); }

void CameraLineSensor::start() {
    if (m_thread.joinable()) return;
    m_impl->source->open();
    m_impl->background.release();
    {
        std::lock_guard<std::mutex> lock(m_impl->grabMutex);
        m_impl->threadEnded = false;
    }
    beginRun();
    m_stop = false;
    m_thread = std::thread([this] { run(); });
}

void CameraLineSensor::stop() {
    if (!m_thread.joinable()) return;
    m_stop = true;
    m_thread.join();
    m_impl->source->close();
    if (status().state == SensorState::Running) setState(SensorState::Stopped, "stopped by user");
}

std::optional<CameraImage> CameraLineSensor::cameraImage() {
    std::lock_guard<std::mutex> lock(m_impl->latestMutex);
    return m_impl->latest;
}

const SensorCalibration& CameraLineSensor::calibration() const noexcept { return m_impl->calibration; }

CameraFrame CameraLineSensor::nextFrame(double timeoutS, int skipFrames) {
    if (skipFrames < 0) throw InvalidArgument("CameraLineSensor::nextFrame: skipFrames must be >= 0, got " + std::to_string(skipFrames));
    Impl& im = *m_impl;
    std::unique_lock<std::mutex> lock(im.grabMutex);
    if (!isRunning() || im.threadEnded)
        throw DeviceError("camera '" + name() + "' is not streaming (" + sensorStateName(status().state) +
                          "): connect the devices (Devices > Connect) and try again");
    const std::uint64_t wanted = im.framesRead + std::uint64_t(skipFrames) + 1;
    ++im.grabRequests;
    const bool got = im.grabCv.wait_for(lock, std::chrono::duration<double>(std::max(0.0, timeoutS)),
                                        [&] { return im.grabbedIndex >= wanted || im.threadEnded; });
    --im.grabRequests;
    if (!got || im.grabbedIndex < wanted) {
        const SensorStatus st = status();
        throw DeviceError("camera '" + name() + "': " +
                          (im.threadEnded ? std::string("stopped before the frame arrived (") + sensorStateName(st.state) +
                                                (st.message.empty() ? "" : ": " + st.message) + ")"
                                          : "no frame within " + std::to_string(timeoutS) + " s (" + std::to_string(skipFrames) +
                                                " skipped first)"));
    }
    CameraFrame f = im.grabbed;
    f.image = im.grabbed.image.clone();  // the next offer() overwrites the shared copy
    return f;
}

CameraLineSensor::LaserFramePair CameraLineSensor::captureLaserPair(const std::function<void(bool)>& setLaser, double timeoutS,
                                                                    int settleFrames) {
    if (!setLaser) throw InvalidArgument("CameraLineSensor::captureLaserPair: no laser switch given");
    LaserFramePair pair;
    setLaser(true);
    try {
        pair.laserOn = nextFrame(timeoutS, settleFrames);
    } catch (...) {
        setLaser(false);  // do not leave the laser on after a failed capture
        throw;
    }
    pair.laserOn.laserOn = true;
    setLaser(false);
    pair.laserOff = nextFrame(timeoutS, settleFrames);
    pair.laserOff.laserOn = false;
    return pair;
}

void CameraLineSensor::run() {
    Impl& im = *m_impl;
    CameraFrame frame;
    ExtractionResult stripe;
    std::uint64_t deviceDrops = 0;
    try {
        while (!m_stop) {
            if (!im.source->read(frame, 0.1)) {
                if (im.source->atEnd()) {
                    setState(SensorState::Stopped, "end of replay");
                    im.ended();
                    return;
                }
                continue;  // timeout: poll the stop flag again
            }
            const std::uint64_t d = im.source->droppedFrames();
            for (; deviceDrops < d; ++deviceDrops) countDrop();
            countFrame();
            im.offer(frame);
            if (!frame.laserOn) {
                im.background = frame.image.clone();
                continue;
            }
            const cv::Mat& bg = (!im.background.empty() && im.background.size() == frame.image.size() &&
                                 im.background.type() == frame.image.type())
                                    ? im.background
                                    : cv::Mat();
            im.extractor.extract(frame.image, bg, stripe);
            LineProfile p;
            im.triangulator.triangulate(stripe, p);
            p.sequence = frame.sequence;
            p.timestampS = frame.timestampS;
            p.sensorId = im.sensorId;
            im.keep(frame, stripe, p);
            publish(std::move(p));
        }
    } catch (const std::exception& e) {
        setState(SensorState::Faulted, name() + ": " + e.what());
    }
    im.ended();
}

}  // namespace qs::hw
