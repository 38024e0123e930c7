#pragma once
// Optional PCL side-by-side for bench_registration (bench only): the PCL headers stay in PclIcp.cpp.
#include <array>
#include <memory>
#include <vector>

#ifndef QS_HAVE_PCL
#define QS_HAVE_PCL 0
#endif

namespace qs::bench {

#if QS_HAVE_PCL
struct PclIcpResult {
    std::array<double, 16> transform{};  ///< row-major 4 x 4, source -> target
    int iterations = 0;
    bool converged = false;
    double fitness = 0.0;  ///< PCL's fitness score: mean squared distance of the pairs (mm^2)
};

/// pcl::IterativeClosestPointWithNormals (point-to-plane, TransformationEstimationPointToPlaneLLS,
/// k-d tree correspondences) on clouds given as xyz triples with their unit normals (xyz triples).
/// The clouds are converted once; run() includes the target k-d tree build, as a fresh alignment does.
class PclPointToPlaneIcp {
public:
    PclPointToPlaneIcp(const std::vector<float>& src, const std::vector<float>& srcNormals,
                       const std::vector<float>& tgt, const std::vector<float>& tgtNormals);
    ~PclPointToPlaneIcp();
    PclIcpResult run(double maxDistanceMm, int maxIterations, double transformationEpsilon);

private:
    struct Impl;
    std::unique_ptr<Impl> m_impl;
};
#endif

}  // namespace qs::bench
