#pragma once
/// \file LineWeights.h
/// Quality weights of one scanline. Internal to core/preprocess.

#include "core/preprocess/PreprocessCommon.h"
#include "core/preprocess/ScanlinePreprocess.h"

namespace qs::pre {

/// Float structure-of-arrays buffers of the weights: the line's points, the across-line
/// direction per point, and the finite points of a neighbouring line (non-finite cells moved far
/// away, so that the nearest-point walk passes over them without a test).
struct WeightBuffers {
    std::vector<float> x, y, z, sx, sy, sz, q, nx, ny, nz;
};

/// Quality weight per compacted point (docs/preprocess.md): viewing and projection cosines,
/// the edge term, the sensor's extraction quality; neighbouring lines refine the normal.
void computeWeights(const Scanline& line, const std::vector<Vec3>& p, const std::vector<std::size_t>& src,
                    const std::vector<Run>& runs, const WeightParams& wp, const Scanline* prev, const Scanline* next,
                    std::vector<float>& w, WeightBuffers& wb);

}  // namespace qs::pre
