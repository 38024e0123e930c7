#include "bench/registration/PclIcp.h"

#if QS_HAVE_PCL
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/registration/icp.h>

namespace qs::bench {

namespace {

using Cloud = pcl::PointCloud<pcl::PointNormal>;

Cloud::Ptr toCloud(const std::vector<float>& xyz, const std::vector<float>& nrm) {
    Cloud::Ptr c(new Cloud);
    c->resize(xyz.size() / 3);
    for (std::size_t i = 0; i < c->size(); ++i) {
        pcl::PointNormal& p = (*c)[i];
        p.x = xyz[3 * i], p.y = xyz[3 * i + 1], p.z = xyz[3 * i + 2];
        p.normal_x = nrm[3 * i], p.normal_y = nrm[3 * i + 1], p.normal_z = nrm[3 * i + 2];
    }
    return c;
}

/// Exposes the iteration count (a protected member in PCL 1.13).
struct Icp : pcl::IterativeClosestPointWithNormals<pcl::PointNormal, pcl::PointNormal> {
    int iterations() const { return nr_iterations_; }
};

}  // namespace

struct PclPointToPlaneIcp::Impl {
    Cloud::Ptr src, tgt;
};

PclPointToPlaneIcp::PclPointToPlaneIcp(const std::vector<float>& src, const std::vector<float>& srcNormals,
                                       const std::vector<float>& tgt, const std::vector<float>& tgtNormals)
    : m_impl(new Impl{toCloud(src, srcNormals), toCloud(tgt, tgtNormals)}) {}

PclPointToPlaneIcp::~PclPointToPlaneIcp() = default;

PclIcpResult PclPointToPlaneIcp::run(double maxDistanceMm, int maxIterations, double transformationEpsilon) {
    Icp icp;
    icp.setInputSource(m_impl->src);
    icp.setInputTarget(m_impl->tgt);
    icp.setMaxCorrespondenceDistance(maxDistanceMm);
    icp.setMaximumIterations(maxIterations);
    icp.setTransformationEpsilon(transformationEpsilon);
    Cloud aligned;
    icp.align(aligned);
    PclIcpResult r;
    const Eigen::Matrix4f t = icp.getFinalTransformation();
    for (int i = 0; i < 4; ++i)
        for (int j = 0; j < 4; ++j) r.transform[std::size_t(4 * i + j)] = double(t(i, j));
    r.iterations = icp.iterations();
    r.converged = icp.hasConverged();
    r.fitness = icp.getFitnessScore(maxDistanceMm);
    return r;
}

}  // namespace qs::bench
#endif
