#include "hardware/camera/FrameReplay.h"

#include "core/common/Error.h"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <filesystem>
#include <thread>

namespace qs::hw {

namespace fs = std::filesystem;

struct FrameReplay::Impl {
    cv::VideoCapture video;
    bool isVideo = false;
    bool ended = false;
    std::int64_t index = 0;
    std::chrono::steady_clock::time_point start{};  ///< realTime: when frame 0 was due
    std::chrono::steady_clock::time_point due{};    ///< realTime: when the frame being read was due
};

FrameReplay::FrameReplay(FrameReplayConfig config) : m_config(std::move(config)), m_impl(std::make_unique<Impl>()) {}
FrameReplay::~FrameReplay() { close(); }

bool FrameReplay::isLaserOffName(const std::string& fileName) {
    std::string l = fs::path(fileName).filename().string();
    for (char& c : l) c = char(std::tolower(static_cast<unsigned char>(c)));
    return l.find("background") != std::string::npos || l.find("laser-off") != std::string::npos ||
           l.find("_off") != std::string::npos;
}

void FrameReplay::open() {
    m_next = 0;
    m_impl->index = 0;
    m_impl->ended = false;
    std::error_code ec;
    if (fs::is_directory(m_config.path, ec)) {
        m_impl->isVideo = false;
        m_files.clear();
        for (const auto& e : fs::directory_iterator(m_config.path, ec)) {
            if (!e.is_regular_file()) continue;
            std::string ext = e.path().extension().string();
            for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
            // .pgm/.ppm/.pnm: the raw Netpbm frames that ffmpeg, v4l2 and ROS image savers write.
            if (ext == ".png" || ext == ".jpg" || ext == ".jpeg" || ext == ".bmp" || ext == ".tif" || ext == ".tiff" ||
                ext == ".pgm" || ext == ".ppm" || ext == ".pnm")
                m_files.push_back(e.path().string());
        }
        std::sort(m_files.begin(), m_files.end());
        if (m_files.empty()) throw FormatError(m_config.path, "", "replay folder contains no images (.png, .jpg, .bmp, .tif, .pgm, .ppm)");
        return;
    }
    if (!fs::exists(m_config.path, ec)) throw FormatError(m_config.path, "", "replay folder or video does not exist");
    m_impl->isVideo = true;
    if (!m_impl->video.open(m_config.path))
        throw FormatError(m_config.path, "", "cannot open the video (no OpenCV backend can decode it)");
}

void FrameReplay::close() {
    if (m_impl && m_impl->video.isOpened()) m_impl->video.release();
}

bool FrameReplay::atEnd() const { return m_impl->ended; }

bool FrameReplay::read(CameraFrame& frame, double timeoutS) {
    if (m_impl->ended) return false;
    if (m_config.realTime) {
        // A camera delivers frame k at its frame time; wait for it, at most timeoutS.
        using Clock = std::chrono::steady_clock;
        if (m_impl->index == 0) m_impl->start = Clock::now();
        const auto due = m_impl->start + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(
                                             double(m_impl->index) * m_config.framePeriodS));
        const auto limit = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                              std::chrono::duration<double>(std::max(0.0, timeoutS)));
        if (due > limit) {
            std::this_thread::sleep_until(limit);
            return false;  // no frame within the timeout; not at the end
        }
        std::this_thread::sleep_until(due);
        m_impl->due = due;
    }
    if (m_impl->isVideo) {
        if (!m_impl->video.read(frame.image) || frame.image.empty()) {
            if (m_config.loop && m_impl->index > 0) {
                m_impl->video.set(cv::CAP_PROP_POS_FRAMES, 0);
                if (m_impl->video.read(frame.image) && !frame.image.empty()) goto haveVideo;
            }
            m_impl->ended = true;
            return false;
        }
    haveVideo:
        frame.laserOn = !m_config.alternateOnOff || (m_impl->index % 2 == 0);
        frame.name = m_config.path + "#" + std::to_string(m_impl->index);
    } else {
        if (m_next >= m_files.size()) {
            if (!m_config.loop) {
                m_impl->ended = true;
                return false;
            }
            m_next = 0;
        }
        const std::string& f = m_files[m_next++];
        frame.image = cv::imread(f, cv::IMREAD_COLOR);
        if (frame.image.empty()) throw FormatError(f, "", "cannot read recorded frame (not an image OpenCV can decode)");
        frame.laserOn = !isLaserOffName(f);
        frame.name = f;
    }
    frame.sequence = m_impl->index;
    // Real time: stamped at its frame time (as a camera stamps the exposure), not when the file
    // was decoded, so the stamps are exactly one period apart whatever the decoding took.
    frame.timestampS = m_config.realTime ? std::chrono::duration<double>(m_impl->due.time_since_epoch()).count()
                                         : double(m_impl->index) * m_config.framePeriodS;
    ++m_impl->index;
    return true;
}

}  // namespace qs::hw
