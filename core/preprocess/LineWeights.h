#pragma once
/// \file LineWeights.h
/// Quality weights of one scanline. Internal to core/preprocess.

#include "core/preprocess/PreprocessCommon.h"
#include "core/preprocess/ScanlinePreprocess.h"

#include <cstdint>

namespace qs::pre {

/// The float structure-of-arrays copy of one scanline's points (a point with a non-finite
/// coordinate moved far away, so that the nearest-point walk passes over it without a test), kept
/// between calls: consecutive lines of a stream are each other's neighbours, so each line is
/// copied once instead of three times (as itself, as the next line's previous one and the previous
/// line's next one). A copy is reused only for the same point array (address and count) with the
/// same contents (compared with a raw copy kept for that: a line rewritten in place is copied
/// again).
struct LineCopy {
    const Eigen::Vector3f* data = nullptr;
    std::vector<float> raw;  // 3 per point, packed xyz
    std::vector<float> x, y, z;
    std::uint64_t used = 0;
};

/// Float structure-of-arrays buffers of the weights: the line's points (own*: a cached copy or
/// x, y, z), the across-line direction per point, the cached line copies.
struct WeightBuffers {
    std::vector<float> x, y, z, sx, sy, sz, q;
    const float* ownX = nullptr;
    const float* ownY = nullptr;
    const float* ownZ = nullptr;
    std::size_t ownCount = 0;  // points behind own* (the compacted points of the last call)
    LineCopy copies[3];
    std::uint64_t clock = 0;
};

/// Quality weight per compacted point (docs/preprocess.md): viewing and projection cosines,
/// the edge term, the sensor's extraction quality; neighbouring lines refine the normal.
void computeWeights(const Scanline& line, const std::vector<Vec3>& p, const std::vector<std::size_t>& src,
                    const std::vector<Run>& runs, const WeightParams& wp, const Scanline* prev, const Scanline* next,
                    std::vector<float>& w, WeightBuffers& wb);

}  // namespace qs::pre
