#pragma once
/// \file LineSmoothing.h
/// Edge-preserving smoothing of one scanline with a bounded displacement. Internal to core/preprocess.

#include "core/preprocess/PreprocessCommon.h"
#include "core/preprocess/ScanlinePreprocess.h"

namespace qs::pre {

/// Float structure-of-arrays buffers of the smoothing, so the window loops vectorise.
struct SmoothBuffers {
    std::vector<float> ox, oy, oz, cx, cy, cz, c2x, c2y, c2z, tx, ty, tz, ax, ay, az, as, aw;
    std::vector<double> disp;  // final displacement per point, mm
    void resize(std::size_t n) {
        for (auto* v : {&ox, &oy, &oz, &cx, &cy, &cz, &c2x, &c2y, &c2z, &tx, &ty, &tz, &ax, &ay, &az, &as, &aw}) v->resize(n);
    }
};

/// Bounded bilateral smoothing along the runs; returns the largest displacement (mm). pf: x, y, z
/// arrays of float(p[i]) when the caller has them (the weights step's copy), else null.
double smooth(std::vector<Vec3>& p, const std::vector<Run>& runs, const LineSmoothingParams& sp, double spacing,
              SmoothBuffers& s, const float* const* pf = nullptr);

}  // namespace qs::pre
