#pragma once
/// \file CameraFrame.h
/// A decoded camera frame and the frame-source interface shared by USB cameras, V4L2 cameras
/// and recorded-frame replay.

#include <opencv2/core.hpp>

#include <cstdint>
#include <string>

namespace qs::hw {

struct CameraFrame {
    cv::Mat image;            ///< CV_8UC3 BGR
    double timestampS = 0.0;  ///< capture time, steady clock seconds (replay: from the frame index, unless realTime)
    std::int64_t sequence = 0;
    /// Whether the laser was on for this frame (replay takes it from the file name; live cameras
    /// report true unless a laser controller says otherwise).
    bool laserOn = true;
    std::string name;         ///< file name for replayed frames, empty otherwise
};

class FrameSource {
public:
    virtual ~FrameSource() = default;
    /// Opens the device or recording. Throws qs::DeviceError ("no camera found ...") or
    /// qs::FormatError (unreadable recording) with the device / file named.
    virtual void open() = 0;
    virtual void close() = 0;
    /// Next frame; false on timeout or at the end of a recording (see atEnd()).
    virtual bool read(CameraFrame& frame, double timeoutS) = 0;
    /// True when a recording has no more frames (live sources: false).
    virtual bool atEnd() const { return false; }
    /// Frames lost by the device queue so far.
    virtual std::uint64_t droppedFrames() const { return 0; }
    virtual std::string name() const = 0;
};

}  // namespace qs::hw
