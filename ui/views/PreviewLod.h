#pragma once
/// \file PreviewLod.h
/// The level-of-detail rule of the live preview. A knot drawn smaller than a pixel adds triangles
/// nobody can see, and on software OpenGL (llvmpipe) every triangle costs set-up time, so the
/// preview draws at most `knotsPerPixel` knots per pixel of the view:
///   idle (no snapshot for PreviewLodParams::idleAfterMs, finished meshes too: the frame of the
///   last scanline keeps the streaming detail, so no streaming frame pays for the refinement): one knot
///   per pixel, counted over the row bands in view only (1280 x 1024: 1.31 M knots, e.g. a
///   2000 x 2000-knot mesh filling the view is drawn at stride 2, 1000 x 1000 knots);
///   streaming: one knot per 8 x 8 pixels (1280 x 1024: 20 k knots, the 2000 x 2000 mesh at
///   stride 16 in steps 1, 2, 4, 8, 16 as it grows).
/// A mesh is drawn with every stride-th row and column (plus the last ones), stride a power of
/// two up to kMaxStride; gaps are always drawn at full resolution. No Qt/VTK types.

#include <cstddef>

namespace qs::ui {

struct PreviewLodParams {
    double idleKnotsPerPixel = 1.0;              ///< idle budget, knots per view pixel
    double streamingKnotsPerPixel = 1.0 / 64.0;  ///< streaming budget, knots per view pixel
    int idleAfterMs = 400;                       ///< no snapshot for this long: idle
};

/// Largest stride of the level of detail.
constexpr int kMaxPreviewStride = 16;

/// Knot budget of a view of widthPx x heightPx pixels (>= 1 knot; 0 for an empty view means 1).
std::size_t previewKnotBudget(int widthPx, int heightPx, bool streaming, const PreviewLodParams& params = {});

/// Smallest power-of-two stride (1 .. kMaxPreviewStride) that draws rows x cols knots within
/// `budget`: (rows / s + 1) * (cols / s + 1) <= budget, or kMaxPreviewStride when none does.
int previewStride(std::size_t rows, std::size_t cols, std::size_t budget);
/// The same rule for `knots` spread over several meshes or bands: knots / s^2 <= budget.
int previewStrideForKnots(std::size_t knots, std::size_t budget);

}  // namespace qs::ui
