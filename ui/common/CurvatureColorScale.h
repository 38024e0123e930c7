#pragma once
/// \file CurvatureColorScale.h
/// The diverging colour scale of the live curvature preview and its legend: blue (minimum) to red
/// (maximum) through cyan, green and yellow, i.e. HSV hue 2/3 -> 0 at full saturation and value
/// (the same scale as CurvatureView's vtkLookupTable with HueRange(0.667, 0)). Values outside the
/// range are clamped to the end colours; undefined values (NaN) are grey. Because the scale is a
/// pure hue ramp, a lit pixel (the colour times a light factor, no specular) keeps its hue, so
/// valueOf() maps a rendered pixel back to the value it shows. Plain bytes, no Qt/VTK types.

#include "ui/common/PreviewColors.h"

#include <optional>

namespace qs::ui {

/// Grey of undefined (NaN) values.
constexpr Rgb kUndefinedCurvatureColor{128, 128, 128};

class CurvatureColorScale {
public:
    /// Maps [minValue, maxValue] to blue..red. Throws InvalidArgument unless minValue < maxValue
    /// and both are finite.
    CurvatureColorScale(double minValue, double maxValue);

    double minValue() const noexcept { return m_min; }
    double maxValue() const noexcept { return m_max; }
    /// Colour of `value` (clamped to the range; grey for NaN).
    Rgb color(double value) const noexcept;
    /// Colour at position t in [0, 1] of the ramp (0 = blue, 1 = red; clamped).
    static Rgb rampColor(double t) noexcept;
    /// The value whose colour has the hue of (r, g, b) (clamped to the range); nullopt when the
    /// colour is not on the scale (saturation below 0.5 or too dark to tell its hue: background,
    /// grey, the unlit pass colours).
    std::optional<double> valueOf(int r, int g, int b) const noexcept;
    /// Width of one colour step (the resolution of valueOf on 8-bit colours): range / 1020.
    double resolution() const noexcept { return (m_max - m_min) / 1020.0; }

private:
    double m_min;
    double m_max;
};

}  // namespace qs::ui
