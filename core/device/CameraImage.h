#pragma once
/// \file CameraImage.h
/// One camera image of a line sensor with the laser line extracted from it, for display (the
/// GUI's live camera view) and diagnosis. Produced by LineSensor::cameraImage().

#include "core/device/LineProfile.h"

#include <cstdint>
#include <vector>

namespace qs {

/// A sub-pixel position of the extracted laser line in image coordinates (pixel centres at
/// integers, u = column, v = row, OpenCV convention).
struct ImageLinePoint {
    float u = 0.0f;
    float v = 0.0f;
};

struct CameraImage {
    int width = 0;   ///< px
    int height = 0;  ///< px
    /// 8-bit grey pixels, row-major, width * height. For colour cameras this is the channel the
    /// line extractor looks at (red for a red laser), so the stripe shows as bright pixels.
    std::vector<std::uint8_t> pixels;
    /// Whether the laser was on when the image was taken (as far as the sensor knows).
    bool laserOn = true;
    /// The extracted line: one point per scanned image line (column or row) where the stripe
    /// was accepted, in scanned-line order. Empty when no stripe was found.
    std::vector<ImageLinePoint> line;
    /// The profile triangulated from `line` (laser-plane coordinates, see LineProfile).
    LineProfile profile;
    /// Capture time, steady-clock seconds (as LineProfile::timestampS).
    double timestampS = 0.0;

    bool empty() const noexcept { return width <= 0 || height <= 0; }
    std::uint8_t at(int u, int v) const { return pixels[std::size_t(v) * std::size_t(width) + std::size_t(u)]; }
};

}  // namespace qs
