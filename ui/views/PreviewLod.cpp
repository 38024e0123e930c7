#include "ui/views/PreviewLod.h"

#include <algorithm>
#include <cmath>

namespace qs::ui {

std::size_t previewKnotBudget(int widthPx, int heightPx, bool streaming, const PreviewLodParams& params) {
    const double pixels = double(std::max(0, widthPx)) * double(std::max(0, heightPx));
    const double perPixel = streaming ? params.streamingKnotsPerPixel : params.idleKnotsPerPixel;
    return std::size_t(std::max(1.0, std::floor(pixels * std::max(0.0, perPixel))));
}

int previewStride(std::size_t rows, std::size_t cols, std::size_t budget) {
    int s = 1;
    while (s < kMaxPreviewStride &&
           double(rows / std::size_t(s) + 1) * double(cols / std::size_t(s) + 1) > double(budget))
        s *= 2;
    return s;
}

int previewStrideForKnots(std::size_t knots, std::size_t budget) {
    int s = 1;
    while (s < kMaxPreviewStride && double(knots) / double(s * s) > double(budget)) s *= 2;
    return s;
}

}  // namespace qs::ui
