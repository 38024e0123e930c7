// occludedTowards (ProfileRayCaster.h): the visibility rays of a profile in packets of 8, tested
// as groups against the BVH with float frustum pre-filters and the exact float triangle test.
// Split from ProfileRayCaster.cpp (the fan); shared helpers in RayCastDetail.h.
#include "core/scene/ProfileRayCaster.h"

#include "core/scene/MeshShape.h"
#include "core/scene/RayCastDetail.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <limits>

namespace qs {

namespace {

using raycast::isIdentity;
using raycast::kAbsMask;
using raycast::ProjBounds;
using raycast::V4d;
using raycast::V4f;
using raycast::V4i;
using raycast::V4l;

// The visibility traversal gets an AVX2 clone next to the baseline SSE2 one (chosen at load time
// by the CPU; the build targets plain x86-64). Neither uses FMA, so both clones compute the same
// values as the scalar float test of Bvh::testTriangle().
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && !defined(QS_NO_SIMD_CLONES)
#define QS_RAYCAST_CLONES __attribute__((noinline, target_clones("avx2", "default")))
#else
#define QS_RAYCAST_CLONES
#endif

constexpr std::size_t kPacket = 8;  // rays per packet (the 8 lanes of an AVX float vector)

/// Visibility rays of one packet, structure of arrays (float, as Bvh::occluded() converts them).
struct Packet {
    alignas(32) float ox[kPacket], oy[kPacket], oz[kPacket], dx[kPacket], dy[kPacket], dz[kPacket];
    alignas(32) float tMin[kPacket], tMax[kPacket];
    alignas(32) int hit[kPacket];  // 1 once blocked; unused lanes are 1 from the start
    std::size_t count = 0;  // rays in use
};

constexpr std::size_t kGroup = 32;  // packets per shared traversal (bits of a 64-bit mask)

/// Half-spaces n.p - off + lim >= 0 (four planes through the target, one per vector lane) and
/// depth <= zFar, in float: the node tests only cull, so they may be float as long as their
/// margins cover the float round-off (`lim` and `zFar` are widened by it; see makeFrustum).
struct Frustum {
    V4f n0, n1, n2;  // plane normals: x, y, z components
    V4f off, l1;     // n.C and the L1 norm of n
    V4f lim;         // -(delta + round-off slack of the plane's sum)
    float zFar = 0.0f, width = 0.0f;
};

/// Bvh::testTriangle() for every ray of the packet against one stored triangle, with the same
/// float operations in the same order (so the same answers) but without branches, so that the
/// compiler vectorises the loop; hit[k] |= "triangle hit with t in (tMin, tMax)", the any-hit
/// condition of Bvh::occluded().
inline void testPacket(Packet& p, const Bvh::StoredTriangle& tr) {
    const float e1x = tr.e1[0], e1y = tr.e1[1], e1z = tr.e1[2];
    const float e2x = tr.e2[0], e2y = tr.e2[1], e2z = tr.e2[2];
    const float v0x = tr.v0[0], v0y = tr.v0[1], v0z = tr.v0[2];
    constexpr float eps = Bvh::kBaryEps;
    for (std::size_t k = 0; k < kPacket; ++k) {
        const float px = p.dy[k] * e2z - p.dz[k] * e2y;
        const float py = p.dz[k] * e2x - p.dx[k] * e2z;
        const float pz = p.dx[k] * e2y - p.dy[k] * e2x;
        const float det = e1x * px + e1y * py + e1z * pz;
        const float invDet = 1.0f / det;
        const float sx = p.ox[k] - v0x, sy = p.oy[k] - v0y, sz = p.oz[k] - v0z;
        const float u = (sx * px + sy * py + sz * pz) * invDet;
        const float qx = sy * e1z - sz * e1y;
        const float qy = sz * e1x - sx * e1z;
        const float qz = sx * e1y - sy * e1x;
        const float v = (p.dx[k] * qx + p.dy[k] * qy + p.dz[k] * qz) * invDet;
        const float t = (e2x * qx + e2y * qy + e2z * qz) * invDet;
        const int ok = int(!(std::fabs(det) < 1e-20f)) & int(!(u < -eps)) & int(!(u > 1.0f + eps)) &
                       int(!(v < -eps)) & int(!(u + v > 1.0f + eps)) & int(!(t <= p.tMin[k])) & int(t < p.tMax[k]);
        p.hit[k] |= ok;
    }
}

typedef float V8f __attribute__((vector_size(32)));
typedef int V8i __attribute__((vector_size(32)));

/// Constants of one object's visibility traversal (mesh frame, float).
struct VisFrame {
    float az[3], azA[3], azL1, azOff;  // depth axis, |az|, its L1 norm, az.C
    float zNear, mz0;
    float zSlack;  // bound on the float round-off of a node's depth zMin
};

/// The 4 children of a Node4 as the frustum tests read them: box centres c, half extents h and
/// margins m, each repeated in both halves of an 8-float vector (one half per plane of a pair).
struct Children {
    V8f c0, c1, c2, h0, h1, h2, m;
    V4f zFarTest;  // each child's depth bound, widened by its margin and the round-off slack
};

/// Bits of the 4 children whose boxes meet frustum `f` (bit k: child k). Its four planes two at
/// a time, each an 8-lane expression (lanes 0-3: plane 2q against children 0-3, lanes 4-7:
/// plane 2q + 1), the coefficients spread from the Frustum's 4-float vectors at use (one
/// shuffle each; precomputed 8-float copies made the group's frusta 19 KB and were slower).
/// Per plane and child the float operations of the binary tree's node test (s + r < lim with
/// s = c.n - off, r = h.|n| + m |n|_1), so the same boxes pass.
__attribute__((always_inline)) inline unsigned meetsChildren(const Frustum& f, const Children& ch) {
    V8f n0[2], n1[2], n2[2], a0[2], a1[2], a2[2], off[2], l1[2], lim[2];
    auto spread = [](const V4f& v, V8f* out) {
        out[0] = __builtin_shufflevector(v, v, 0, 0, 0, 0, 1, 1, 1, 1);
        out[1] = __builtin_shufflevector(v, v, 2, 2, 2, 2, 3, 3, 3, 3);
    };
    spread(f.n0, n0);
    spread(f.n1, n1);
    spread(f.n2, n2);
    spread(f.off, off);
    spread(f.l1, l1);
    spread(f.lim, lim);
    for (int q = 0; q < 2; ++q) {  // |n|: |float(x)| = float(|x|)
        a0[q] = reinterpret_cast<V8f>(reinterpret_cast<V8i>(n0[q]) & 0x7fffffff);
        a1[q] = reinterpret_cast<V8f>(reinterpret_cast<V8i>(n1[q]) & 0x7fffffff);
        a2[q] = reinterpret_cast<V8f>(reinterpret_cast<V8i>(n2[q]) & 0x7fffffff);
    }
    const V8f s0 = ch.c0 * n0[0] + ch.c1 * n1[0] + ch.c2 * n2[0] - off[0];
    const V8f r0 = ch.h0 * a0[0] + ch.h1 * a1[0] + ch.h2 * a2[0] + ch.m * l1[0];
    const V8f s1 = ch.c0 * n0[1] + ch.c1 * n1[1] + ch.c2 * n2[1] - off[1];
    const V8f r1 = ch.h0 * a0[1] + ch.h1 * a1[1] + ch.h2 * a2[1] + ch.m * l1[1];
    const V8i bad = ((s0 + r0) < lim[0]) | ((s1 + r1) < lim[1]);
    V4i b0, b1;
    std::memcpy(&b0, &bad, sizeof b0);
    std::memcpy(&b1, reinterpret_cast<const char*>(&bad) + sizeof b0, sizeof b1);
    const V4i all = b0 | b1 | (ch.zFarTest > f.zFar);
#if defined(__SSE__)
    return ~unsigned(__builtin_ia32_movmskps(reinterpret_cast<V4f>(all))) & 0xfu;
#else
    return unsigned(!all[0]) | unsigned(!all[1]) << 1 | unsigned(!all[2]) << 2 | unsigned(!all[3]) << 3;
#endif
}

inline V4f load4(const float* p) {
    V4f v;
    std::memcpy(&v, p, sizeof v);
    return v;
}

/// One group's traversal of the 4-wide tree: every packet of `packs[0..packets)` (frusta[p];
/// frusta[packets] bounds the group) against the leaves whose boxes meet its frustum. A popped
/// Node4's 4 child boxes are tested at once: against the group's frustum while every packet is
/// active and the box is larger than the group's footprint, else against each active packet's
/// (boxes closer to the target than zNear are kept untested). Leaf children's triangles are
/// tested at once, interior children pushed with their packet masks (and prefetched: both
/// cache lines of a pushed node start loading while the nodes before it are processed). A
/// packet whose rays are all blocked leaves the active mask.
QS_RAYCAST_CLONES void traverseGroup(const Bvh::Node4* nodes, const Bvh::StoredTriangle* st, Packet* packs,
                                     const Frustum* frusta, std::size_t packets, const VisFrame& vf) {
    const std::uint64_t full = packets >= 64 ? ~std::uint64_t(0) : (std::uint64_t(1) << packets) - 1;
    std::uint64_t done = 0;
    const Frustum& groupFr = frusta[packets];
    // Each pop pushes at most 4 and the tree is at most 100 levels deep (the build's cap).
    constexpr int kStack = 4 * 101;
    std::uint32_t stack[kStack];
    std::uint64_t stackMask[kStack];
    int sp = 0;
    stack[sp] = 0;
    stackMask[sp++] = full;
    while (sp > 0) {
        --sp;
        const Bvh::Node4& node = nodes[stack[sp]];
        const std::uint64_t mask = stackMask[sp] & ~done;
        if (!mask) continue;
        const V4f lo0 = load4(node.bmin[0]), lo1 = load4(node.bmin[1]), lo2 = load4(node.bmin[2]);
        const V4f hi0 = load4(node.bmax[0]), hi1 = load4(node.bmax[1]), hi2 = load4(node.bmax[2]);
        const V4f c0 = 0.5f * (lo0 + hi0), c1 = 0.5f * (lo1 + hi1), c2 = 0.5f * (lo2 + hi2);
        const V4f h0 = 0.5f * (hi0 - lo0), h1 = 0.5f * (hi1 - lo1), h2 = 0.5f * (hi2 - lo2);
        const V4f zc = c0 * vf.az[0] + c1 * vf.az[1] + c2 * vf.az[2] - vf.azOff;
        const V4f zMin = zc - (h0 * vf.azA[0] + h1 * vf.azA[1] + h2 * vf.azA[2]);
        const V4i farV = (zMin - vf.zSlack) > vf.zNear;  // nearer to the target: no cheap bound, keep
        const V4f hSum = h0 + h1 + h2;
        const V4f m = 1e-3f * hSum + vf.mz0;
        const V4i bigV = hSum > groupFr.width;
        Children ch;
        auto dup = [](const V4f& v, V8f& out) { out = __builtin_shufflevector(v, v, 0, 1, 2, 3, 0, 1, 2, 3); };
        dup(c0, ch.c0);
        dup(c1, ch.c1);
        dup(c2, ch.c2);
        dup(h0, ch.h0);
        dup(h1, ch.h1);
        dup(h2, ch.h2);
        dup(m, ch.m);
        ch.zFarTest = zMin - m * vf.azL1 - vf.zSlack;
#if defined(__SSE__)
        const unsigned far = unsigned(__builtin_ia32_movmskps(reinterpret_cast<V4f>(farV)));
        const unsigned big = unsigned(__builtin_ia32_movmskps(reinterpret_cast<V4f>(bigV)));
#else
        unsigned far = 0, big = 0;
        for (int k = 0; k < 4; ++k) {
            far |= unsigned(farV[k] != 0) << k;
            big |= unsigned(bigV[k] != 0) << k;
        }
#endif
        const unsigned byGroup = mask == full ? far & big : 0u;
        const unsigned byPacket = far & ~byGroup;
        const unsigned groupPass = byGroup ? meetsChildren(groupFr, ch) : 0u;
        std::uint64_t keep[4];
        for (int k = 0; k < 4; ++k) keep[k] = (far >> k & 1u) == 0 || (groupPass >> k & 1u) ? mask : 0;
        if (byPacket) {
            for (std::uint64_t bits = mask; bits; bits &= bits - 1) {
                const int p = __builtin_ctzll(bits);
                const unsigned pass = meetsChildren(frusta[p], ch) & byPacket;
                const std::uint64_t bit = std::uint64_t(1) << p;
                keep[0] |= (pass & 1u) ? bit : 0;
                keep[1] |= (pass & 2u) ? bit : 0;
                keep[2] |= (pass & 4u) ? bit : 0;
                keep[3] |= (pass & 8u) ? bit : 0;
            }
        }
        for (int k = 3; k >= 0; --k) {
            std::uint64_t km = keep[k] & ~done;
            if (!km) continue;
            if (node.count[k] == Bvh::kInner) {
                __builtin_prefetch(nodes + node.child[k]);
                __builtin_prefetch(reinterpret_cast<const char*>(nodes + node.child[k]) + 64);
                stack[sp] = node.child[k];
                stackMask[sp++] = km;
                continue;
            }
            const std::uint32_t first = node.child[k], last = first + node.count[k];
            for (; km; km &= km - 1) {
                const int p = __builtin_ctzll(km);
                Packet& pk = packs[std::size_t(p)];
                for (std::uint32_t t = first; t < last; ++t) testPacket(pk, st[t]);
                int all = 1;  // unused lanes start (and stay) at 1, so all 8 lanes are checked
                for (std::size_t j = 0; j < kPacket; ++j) all &= pk.hit[j];
                if (all) done |= std::uint64_t(1) << p;
            }
        }
    }
}

}  // namespace

void occludedTowards(const Scene& scene, const Eigen::Vector3d& target, const std::vector<Ray>& rays,
                     const std::vector<double>& tMin, const std::vector<double>& tMax,
                     std::vector<char>& occluded, ProfileRayCasterWorkspace& ws) {
    const std::size_t n = rays.size();
    occluded.assign(n, 0);
    if (n == 0) return;
    // Cone axis from the target towards the rays' origins: the mean direction of up to 64 rays
    // spread over the batch (any axis inside the rays' cone serves; a ray more than 80 degrees off
    // it is cast on its own below).
    double ax0 = 0.0, ax1 = 0.0, ax2 = 0.0;
    const std::size_t step = std::max<std::size_t>(1, n / 64);
    for (std::size_t i = 0; i < n; i += step) {
        const Eigen::Vector3d& d = rays[i].direction;
        const double il = 1.0 / std::sqrt(d.x() * d.x() + d.y() * d.y() + d.z() * d.z());
        ax0 -= d.x() * il;
        ax1 -= d.y() * il;
        ax2 -= d.z() * il;
    }
    Eigen::Vector3d axis(ax0, ax1, ax2);
    std::vector<char>& slow = ws.slow;
    slow.resize(n);
    // dev2: the largest squared distance of a fast ray's end from the target, a bound on how far
    // the rays' lines pass from it (mm; rigid transforms keep it, the round-off is in `dev`);
    // origin2: the fast rays' largest squared |origin| (for the float round-off of the bounds).
    double dev2 = 0.0, origin2 = 0.0;
    std::size_t slowCount = 0;
    if (axis.norm() < 1e-6) {
        std::fill(slow.begin(), slow.end(), 1);
        slowCount = n;
    } else {
        axis.normalize();
        const double cos80 = std::cos(80.0 * 3.14159265358979323846 / 180.0);
        for (std::size_t i = 0; i < n; ++i) {
            const Eigen::Vector3d& o = rays[i].origin;
            const Eigen::Vector3d& d = rays[i].direction;
            const double len = std::sqrt(d.x() * d.x() + d.y() * d.y() + d.z() * d.z());
            const double t = tMax[i];
            const double ex = o.x() + t * d.x() - target.x(), ey = o.y() + t * d.y() - target.y(),
                         ez = o.z() + t * d.z() - target.z();
            const double end2 = ex * ex + ey * ey + ez * ez;
            const double miss = 1e-3 + 1e-6 * len * t;  // how far from the target the ray may end
            const bool sl = !(-(d.x() * axis.x() + d.y() * axis.y() + d.z() * axis.z()) > cos80 * len) ||
                            !(end2 <= miss * miss) || !(tMin[i] >= 0.0);
            slow[i] = sl;
            slowCount += sl;
            if (!sl) {
                dev2 = std::max(dev2, end2);
                origin2 = std::max(origin2, (o.x() * o.x() + o.y() * o.y()) + o.z() * o.z());
            }
        }
    }
    if (slowCount > 0)
        for (std::size_t i = 0; i < n; ++i)
            if (slow[i]) occluded[i] = scene.occluded(rays[i], tMin[i], tMax[i]);
    for (std::size_t j = 0; j < scene.size(); ++j) {
        const SceneObject& ob = scene.object(j);
        const Eigen::Isometry3d inv = ob.pose.inverse();
        const auto* mesh = dynamic_cast<const MeshShape*>(ob.shape.get());
        if (!mesh) {
            for (std::size_t i = 0; i < n; ++i)
                if (!slow[i] && !occluded[i])
                    occluded[i] = ob.shape->occluded(Ray{inv * rays[i].origin, inv.linear() * rays[i].direction}, tMin[i], tMax[i]);
            continue;
        }
        const Bvh& bvh = mesh->bvh();
        const bool identity = isIdentity(ob.pose);
        const Eigen::Vector3d cl = inv * target, az = inv.linear() * axis;
        const Eigen::Vector3d ax = az.unitOrthogonal(), ay = az.cross(ax);
        // The rays still to decide (branch-free compaction).
        ws.live.resize(n);
        std::size_t nLive = 0;
        for (std::size_t i = 0; i < n; ++i) {
            ws.live[nLive] = std::uint32_t(i);
            nLive += std::size_t(!slow[i] && !occluded[i]);
        }
        if (nLive == 0) continue;
        const double dev = std::sqrt(dev2) + 1e-6 * (std::sqrt(origin2) + inv.translation().norm() + cl.norm());
        const Aabb rootBox = bvh.bounds();
        const double mz0 = 1e-5 * ((rootBox.centre() - cl).norm() + rootBox.extent().norm() + cl.norm() + 1.0);
        const double zNear = 100.0 * dev + 1e-6;  // closer to the target than this: no cheap bound, keep
        Packet packs[kGroup];
        Frustum frusta[kGroup + 1];
        VisFrame vf;
        for (int k = 0; k < 3; ++k) {
            vf.az[k] = static_cast<float>(az[k]);
            vf.azA[k] = std::fabs(vf.az[k]);
        }
        vf.azL1 = vf.azA[0] + vf.azA[1] + vf.azA[2];
        vf.azOff = static_cast<float>(az.dot(cl));
        vf.zNear = static_cast<float>(zNear);
        vf.mz0 = static_cast<float>(mz0);
        // Float round-off of the node tests: a sum of products of coordinates (at most `coordMax`
        // in magnitude: node box centres and extents, the target) with coefficients of L1 norm
        // l1 errs by less than ~8 ulp(l1 coordMax); 2e-6 l1 coordMax covers it with room to spare.
        const double coordMax = std::max({rootBox.min.cwiseAbs().maxCoeff(), rootBox.max.cwiseAbs().maxCoeff(),
                                          cl.cwiseAbs().maxCoeff()}) +
                                rootBox.extent().maxCoeff() + 1.0;
        const double slackPerL1 = 2e-6 * coordMax;
        vf.zSlack = static_cast<float>(slackPerL1 * (double(vf.azL1) + 1.0));
        const double c0 = cl.x(), c1 = cl.y(), c2 = cl.z();
        // Frustum with its apex at C from a packet's (group's) bounds: a point p of ray k's segment
        // (depth z = (p - C).az >= 0) has |(p - C).ax - proj_k.x z| <= 2 dev sqrt(1 + proj_k.x^2)
        // (the functional vanishes on the line through C and the ray's origin), so
        // x >= xLo z - delta, x <= xHi z + delta. Float coefficients, the limits widened by the
        // round-off slack (the tests only cull).
        // The four planes' normals are A_k + B az_k per component k, one 4-double vector each
        // (A = (ax_k, -ax_k, ay_k, -ay_k), B = (-xLo, xHi, -yLo, yHi)): the same values as
        // ax - xLo az, xHi az - ax, ay - yLo az, yHi az - ay (negation is exact).
        const V4d pA0 = {ax.x(), -ax.x(), ay.x(), -ay.x()}, pA1 = {ax.y(), -ax.y(), ay.y(), -ay.y()},
                  pA2 = {ax.z(), -ax.z(), ay.z(), -ay.z()};
        auto makeFrustum = [&](const ProjBounds& b, Frustum& fr) {
            const double delta = 4.0 * dev * (1.0 + b.big) + 1e-9;
            fr.zFar = static_cast<float>(b.zFar + mz0 + vf.zSlack);
            fr.width = static_cast<float>(std::max(b.xHi - b.xLo, b.yHi - b.yLo) * std::max(b.zFar, 0.0));
            const V4d pB = {-b.xLo, b.xHi, -b.yLo, b.yHi};
            const V4d p0 = pA0 + pB * az.x(), p1 = pA1 + pB * az.y(), p2 = pA2 + pB * az.z();
            // |p| lane by lane, inline (a V4d function argument changes the ABI without AVX).
            const V4d q0 = reinterpret_cast<V4d>(reinterpret_cast<V4l>(p0) & kAbsMask);
            const V4d q1 = reinterpret_cast<V4d>(reinterpret_cast<V4l>(p1) & kAbsMask);
            const V4d q2 = reinterpret_cast<V4d>(reinterpret_cast<V4l>(p2) & kAbsMask);
            const V4d l1 = (q0 + q1) + q2;
            fr.off = __builtin_convertvector((p0 * c0 + p1 * c1) + p2 * c2, V4f);
            fr.n0 = __builtin_convertvector(p0, V4f);
            fr.n1 = __builtin_convertvector(p1, V4f);
            fr.n2 = __builtin_convertvector(p2, V4f);
            fr.l1 = __builtin_convertvector(l1, V4f);
            fr.lim = __builtin_convertvector(-(delta + slackPerL1 * (l1 + 1.0)), V4f);
        };
        // Groups of kGroup packets share one traversal: big nodes are tested against the group's
        // frustum only (while every packet is still active), small ones against each packet's.
        for (std::size_t g0 = 0; g0 < nLive; g0 += kPacket * kGroup) {
            const std::size_t groupEnd = std::min(nLive, g0 + kPacket * kGroup);
            const std::size_t packets = (groupEnd - g0 + kPacket - 1) / kPacket;
            ProjBounds group;
            for (std::size_t pi = 0; pi < packets; ++pi) {
                const std::size_t p0 = g0 + pi * kPacket;
                const std::size_t cnt = std::min(groupEnd, p0 + kPacket) - p0;
                Packet& pk = packs[pi];
                pk.count = cnt;
                ProjBounds b;
                for (std::size_t k = 0; k < kPacket; ++k) {
                    const bool on = k < cnt;
                    const std::size_t i = ws.live[on ? p0 + k : p0];
                    // The local ray as Scene::occluded() computes it, in float as Bvh::occluded() converts it.
                    // (references to the stage ray for an identity pose: no copies)
                    Eigen::Vector3d oT, dT;
                    if (!identity) {
                        oT = inv * rays[i].origin;
                        dT = inv.linear() * rays[i].direction;
                    }
                    const Eigen::Vector3d& o = identity ? rays[i].origin : oT;
                    const Eigen::Vector3d& d = identity ? rays[i].direction : dT;
                    pk.ox[k] = static_cast<float>(o.x());
                    pk.oy[k] = static_cast<float>(o.y());
                    pk.oz[k] = static_cast<float>(o.z());
                    pk.dx[k] = static_cast<float>(d.x());
                    pk.dy[k] = static_cast<float>(d.y());
                    pk.dz[k] = static_cast<float>(d.z());
                    // Unused lanes get an empty range: t <= +inf always holds.
                    pk.tMin[k] = on ? static_cast<float>(tMin[i]) : std::numeric_limits<float>::infinity();
                    pk.tMax[k] = static_cast<float>(std::min(tMax[i], double(std::numeric_limits<float>::max())));
                    pk.hit[k] = on ? 0 : 1;  // an unused lane counts as blocked (never read back)
                    if (!on) continue;
                    // Gnomonic coordinates seen from the target: (q - C).(ax, ay) / (q - C).az.
                    const double q0 = o.x() - c0, q1 = o.y() - c1, q2 = o.z() - c2;
                    const double z = q0 * az.x() + q1 * az.y() + q2 * az.z();
                    const double farZ = tMin[i] == 0.0 ? z : z + std::fabs(tMin[i]) * d.norm();
                    const double iz = 1.0 / z;
                    const double px = (q0 * ax.x() + q1 * ax.y() + q2 * ax.z()) * iz;
                    const double py = (q0 * ay.x() + q1 * ay.y() + q2 * ay.z()) * iz;
                    b.xLo = std::min(b.xLo, px);
                    b.xHi = std::max(b.xHi, px);
                    b.yLo = std::min(b.yLo, py);
                    b.yHi = std::max(b.yHi, py);
                    b.zFar = std::max(b.zFar, farZ);
                    b.big = std::max(b.big, std::max(std::fabs(px), std::fabs(py)));
                }
                makeFrustum(b, frusta[pi]);
                group.add(b);
            }
            makeFrustum(group, frusta[packets]);
            traverseGroup(bvh.nodes4(), bvh.storedTriangles(), packs, frusta, packets, vf);
            for (std::size_t pi = 0; pi < packets; ++pi) {
                const Packet& pk = packs[pi];
                for (std::size_t k = 0; k < pk.count; ++k)
                    if (pk.hit[k]) occluded[ws.live[g0 + pi * kPacket + k]] = 1;
            }
        }
    }
}

}  // namespace qs
