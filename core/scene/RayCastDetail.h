// Internal to core/scene's ray casters (ProfileRayCaster.cpp: the fan; ProfileVisibility.cpp: the
// visibility rays): the GCC vector types of their float pre-filters, lane reductions, and the
// small helpers both use. Not part of the scene API; include only from those two files.
#pragma once

#include <Eigen/Geometry>

#include <algorithm>

namespace qs {
namespace raycast {

typedef double V4d __attribute__((vector_size(32)));
typedef float V4f __attribute__((vector_size(16)));  // the fan's 4-ray tests (SSE2 lanes)
typedef int V4i __attribute__((vector_size(16)));
typedef long long V4l __attribute__((vector_size(32)));
constexpr long long kAbsMask = 0x7fffffffffffffffLL;  // clears a double's sign bit

/// Smallest / largest lane of a 4-float vector.
inline float hmin(V4f v) {
    const V4f a = __builtin_shuffle(v, V4i{2, 3, 0, 1});
    const V4f m = v < a ? v : a;
    const V4f b = __builtin_shuffle(m, V4i{1, 0, 3, 2});
    return (m < b ? m : b)[0];
}
inline float hmax(V4f v) {
    const V4f a = __builtin_shuffle(v, V4i{2, 3, 0, 1});
    const V4f m = v > a ? v : a;
    const V4f b = __builtin_shuffle(m, V4i{1, 0, 3, 2});
    return (m > b ? m : b)[0];
}

/// Whether `pose` is exactly the identity (then a local ray is the stage ray, bit for bit, as
/// Scene's transform by the identity gives it).
inline bool isIdentity(const Eigen::Isometry3d& pose) {
    const Eigen::Matrix4d& m = pose.matrix();
    for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c)
            if (m(r, c) != (r == c ? 1.0 : 0.0)) return false;
    return true;
}

/// Bounds of a packet's (or group's) rays in the gnomonic coordinates seen from the target.
struct ProjBounds {
    double xLo = 1e300, xHi = -1e300, yLo = 1e300, yHi = -1e300, zFar = -1e300, big = 0.0;
    void add(const ProjBounds& b) {
        xLo = std::min(xLo, b.xLo);
        xHi = std::max(xHi, b.xHi);
        yLo = std::min(yLo, b.yLo);
        yHi = std::max(yHi, b.yHi);
        zFar = std::max(zFar, b.zFar);
        big = std::max(big, b.big);
    }
};

}  // namespace raycast
}  // namespace qs
