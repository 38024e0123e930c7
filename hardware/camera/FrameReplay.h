#pragma once
/// \file FrameReplay.h
/// Plays recorded camera frames: a folder of images (sorted by file name; .png .jpg .jpeg .bmp
/// .tif .tiff .pgm .ppm .pnm) or a video file. Laser state per frame: for a folder, a file whose name contains
/// "background", "laser-off" or "_off" is a laser-off frame, every other is laser-on; for a
/// video, `alternateOnOff` makes even frames laser-on and odd frames laser-off (otherwise all on).
/// Timestamps are frameIndex * framePeriodS, or with `realTime` (a replay used as a live device,
/// as DEVICES.json does) the steady-clock time each frame is due (frame 0 at the first read, then
/// one framePeriodS apart; a frame is delivered at that time, or at once when the reader is late).

#include "hardware/camera/CameraFrame.h"

#include <memory>
#include <string>
#include <vector>

namespace qs::hw {

struct FrameReplayConfig {
    std::string path;             ///< folder or video file
    double framePeriodS = 1.0 / 30.0;
    bool alternateOnOff = false;  ///< video only
    bool loop = false;            ///< restart at the end instead of ending
    /// Deliver frame k no earlier than (first read) + k * framePeriodS and stamp it with that steady-clock
    /// frame time (seconds, the LineProfile::timestampS base), like a camera. A scan session
    /// takes the first profile exposed after the stage settled: with index timestamps (false) a
    /// replay could never give one ("no profile within 3 s after the stage settled").
    bool realTime = false;
};

class FrameReplay : public FrameSource {
public:
    explicit FrameReplay(FrameReplayConfig config);
    ~FrameReplay() override;
    /// Throws qs::FormatError when the folder has no images or the video cannot be opened.
    void open() override;
    void close() override;
    /// Reads and decodes the next frame; throws qs::FormatError naming an unreadable image.
    bool read(CameraFrame& frame, double timeoutS) override;
    bool atEnd() const override;
    std::string name() const override { return "replay:" + m_config.path; }
    /// The image files of a folder replay, in play order (after open()).
    const std::vector<std::string>& files() const noexcept { return m_files; }

    /// True when a file name marks a laser-off frame.
    static bool isLaserOffName(const std::string& fileName);

    struct Impl;

private:
    FrameReplayConfig m_config;
    std::vector<std::string> m_files;
    std::size_t m_next = 0;
    std::unique_ptr<Impl> m_impl;
};

}  // namespace qs::hw
