#include "ui/common/CurvatureColorScale.h"

#include "core/common/Error.h"
#include "core/common/Format.h"

#include <algorithm>
#include <cmath>

namespace qs::ui {
namespace {
constexpr double kHueMin = 2.0 / 3.0;  // blue
}

CurvatureColorScale::CurvatureColorScale(double minValue, double maxValue) : m_min(minValue), m_max(maxValue) {
    if (!std::isfinite(minValue) || !std::isfinite(maxValue) || !(minValue < maxValue))
        throw InvalidArgument("curvature colour scale: range [" + formatNumber(minValue, 6) + ", " +
                              formatNumber(maxValue, 6) + "] must be finite with min < max");
}

Rgb CurvatureColorScale::rampColor(double t) noexcept {
    t = std::clamp(std::isfinite(t) ? t : 0.0, 0.0, 1.0);
    // Hue in sixths of the circle: 4 (blue) -> 0 (red) over t = 0 -> 1.
    const double h = (1.0 - t) * kHueMin * 6.0;
    const int sector = std::min(3, int(h));
    const double f = h - double(sector);
    auto byte = [](double v) { return std::uint8_t(std::lround(255.0 * std::clamp(v, 0.0, 1.0))); };
    switch (sector) {
    case 0: return {255, byte(f), 0};              // red -> yellow
    case 1: return {byte(1.0 - f), 255, 0};        // yellow -> green
    case 2: return {0, 255, byte(f)};              // green -> cyan
    default: return {0, byte(1.0 - f), 255};       // cyan -> blue
    }
}

Rgb CurvatureColorScale::color(double value) const noexcept {
    if (std::isnan(value)) return kUndefinedCurvatureColor;
    return rampColor((value - m_min) / (m_max - m_min));
}

std::optional<double> CurvatureColorScale::valueOf(int r, int g, int b) const noexcept {
    const int hi = std::max({r, g, b}), lo = std::min({r, g, b});
    if (hi < 24 || double(hi - lo) < 0.5 * double(hi)) return std::nullopt;
    const double d = double(hi - lo);
    double h;  // in sixths
    if (hi == r)
        h = double(g - b) / d;  // -1..1 around red; the ramp has no magenta side
    else if (hi == g)
        h = 2.0 + double(b - r) / d;
    else
        h = 4.0 + double(r - g) / d;
    if (h < 0.0) h = 0.0;  // magenta-ish: beyond red
    h = std::min(h, 4.0);   // violet: beyond blue
    const double t = 1.0 - h / (kHueMin * 6.0);
    return m_min + std::clamp(t, 0.0, 1.0) * (m_max - m_min);
}

}  // namespace qs::ui
