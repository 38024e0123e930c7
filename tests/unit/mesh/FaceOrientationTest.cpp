// Face orientation: one decision per grid (FaceOrientation.h), used by every face writer, gives
// faces whose normals point towards the sensor for sweeps along +n and -n, for range grids
// (towards their viewpoint) and for a mesh PLY read back (its winding is kept).
#include "core/io/MeshPly.h"
#include "core/io/ScalarFieldPly.h"
#include "core/mesh/FaceOrientation.h"
#include "core/mesh/GridTriangulation.h"
#include "core/mesh/MeshPass.h"
#include "core/sim/ScanSimulator.h"
#include "tests/unit/mesh/MeshTestScenes.h"

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <sstream>
#include <string>
#include <vector>

using namespace qs;
using namespace qs::test;

namespace {

/// Newell normal of a polygon (any winding, also non-planar quads).
Eigen::Vector3d polygonNormal(const std::vector<Eigen::Vector3d>& p) {
    Eigen::Vector3d n = Eigen::Vector3d::Zero();
    for (std::size_t i = 0; i < p.size(); ++i) {
        const Eigen::Vector3d& a = p[i];
        const Eigen::Vector3d& b = p[(i + 1) % p.size()];
        n += Eigen::Vector3d((a.y() - b.y()) * (a.z() + b.z()), (a.z() - b.z()) * (a.x() + b.x()),
                             (a.x() - b.x()) * (a.y() + b.y()));
    }
    return n;
}

/// The viewpoint of a face: the mean laser origin of the rows of its corners.
Eigen::Vector3d viewOf(const QuadGrid& g, const std::vector<std::uint32_t>& knots) {
    Eigen::Vector3d o = Eigen::Vector3d::Zero();
    for (std::uint32_t k : knots) o += g.rowInfo(int(k / std::uint32_t(g.cols()))).laserOrigin;
    return o / double(knots.size());
}

/// Faces (knot indices) whose normal points towards their viewpoint.
template <class Faces>
std::size_t facingTheSensor(const QuadGrid& g, const Faces& faces) {
    std::size_t n = 0;
    for (const auto& f : faces) {
        std::vector<std::uint32_t> k(f.begin(), f.end());
        std::vector<Eigen::Vector3d> p;
        for (std::uint32_t i : k) p.push_back(g.positions()[i].cast<double>());
        Eigen::Vector3d centre = Eigen::Vector3d::Zero();
        for (const auto& q : p) centre += q;
        centre /= double(p.size());
        n += polygonNormal(p).dot(viewOf(g, k) - centre) > 0.0 ? 1 : 0;
    }
    return n;
}

/// The faces of an ascii PLY (after `vertices` vertex lines), as vertex indices.
std::vector<std::vector<std::uint32_t>> asciiPlyFaces(const std::string& ply, std::size_t vertices,
                                                      std::vector<Eigen::Vector3d>* xyz = nullptr) {
    std::istringstream in(ply.substr(ply.find("end_header\n") + 11));
    std::string line;
    for (std::size_t i = 0; i < vertices && std::getline(in, line); ++i)
        if (xyz) {
            std::istringstream v(line);
            Eigen::Vector3d p;
            v >> p.x() >> p.y() >> p.z();
            xyz->push_back(p);
        }
    std::vector<std::vector<std::uint32_t>> faces;
    while (std::getline(in, line)) {
        std::istringstream f(line);
        int n = 0;
        f >> n;
        std::vector<std::uint32_t> idx(static_cast<std::size_t>(n));
        for (auto& i : idx) f >> i;
        faces.push_back(idx);
    }
    return faces;
}

/// Sign of the sweep along the laser-plane normal: +1 when the rows advance along +n.
int sweepSign(const QuadGrid& g) {
    const Eigen::Vector3d step = g.rowInfo(g.rows() - 1).laserOrigin - g.rowInfo(0).laserOrigin;
    return step.dot(g.rowInfo(0).planeNormal) > 0.0 ? 1 : -1;
}

}  // namespace

TEST(FaceOrientation, SweepsAlongPlusAndMinusNBothGiveFacesTowardsTheLaser) {
    // The demo's sample scans, acquired along +n and (lines reversed: the same positions) along
    // -n. Before the per-grid decision every face of the +n sweeps pointed away from the laser.
    for (const std::string& name : sampleScanNames()) {
        ScanPass pass = sampleScan(name);
        for (const bool reversed : {false, true}) {
            SCOPED_TRACE(name + (reversed ? " swept along -n" : " swept along +n"));
            if (reversed) std::reverse(pass.lines.begin(), pass.lines.end());
            const MeshResult r = meshPass(pass, MesherParams{});
            ASSERT_EQ(sweepSign(r.grid), reversed ? -1 : 1);
            // The decision is stored with the grid, and differs between the two sweeps.
            EXPECT_EQ(r.grid.storedFaceWinding(), reversed ? FaceWinding::Forward : FaceWinding::Reversed);
            ASSERT_GT(r.quads.size(), 1000u);
            const std::size_t quadsOk = facingTheSensor(r.grid, r.quads);
            const auto tris = triangulateGrid(r.grid);
            const std::size_t trisOk = facingTheSensor(r.grid, tris);
            // Every triangle (no triangle across a depth jump: shadowed-edge test) faces the laser.
            EXPECT_EQ(trisOk, tris.size());
            if (name == "freeform") {
                EXPECT_EQ(quadsOk, r.quads.size());
            } else {
                // Quads are not cut at depth jumps (sphere/cylinder silhouettes on the floor, the
                // occluder's rim): a few cells there stand edge-on to the ray.
                EXPECT_GE(double(quadsOk), 0.995 * double(r.quads.size()));
            }
        }
    }
}

TEST(FaceOrientation, MeshPlyAndScalarFieldPlyFacesPointTowardsTheLaserAndAReadBackMeshKeepsThem) {
    ScanPass pass = sampleScan("freeform");
    for (const bool reversed : {false, true}) {
        SCOPED_TRACE(reversed ? "swept along -n" : "swept along +n");
        if (reversed) std::reverse(pass.lines.begin(), pass.lines.end());
        const MeshResult r = meshPass(pass, MesherParams{});
        MeshPlyWriteOptions ascii;
        ascii.encoding = PlyEncoding::Ascii;
        const std::string ply = formatMeshPly(r.grid, {}, ascii);
        const auto faces = asciiPlyFaces(ply, r.grid.knotCount());
        ASSERT_EQ(faces.size(), r.quads.size());
        EXPECT_EQ(facingTheSensor(r.grid, faces), faces.size());
        // Same faces as quadFaces, in the same order.
        for (std::size_t i = 0; i < faces.size(); ++i)
            ASSERT_TRUE(std::equal(faces[i].begin(), faces[i].end(), r.quads[i].begin()));

        // Read back: no laser origins in the file, the grid keeps the file's winding, and writing
        // it again gives the same bytes (ascii and binary).
        const MeshPlyData back = parseMeshPly(ply, "back.ply");
        EXPECT_EQ(back.grid.storedFaceWinding(), r.grid.storedFaceWinding());
        EXPECT_EQ(formatMeshPly(back.grid, {}, ascii), ply);
        const std::string bin = formatMeshPly(r.grid);
        EXPECT_EQ(formatMeshPly(parseMeshPly(bin, "back.bin.ply").grid), bin);

        // The scalar-field PLY (valid knots only): vertex k is the k-th valid knot.
        std::vector<std::uint32_t> knotOf;
        for (std::size_t i = 0; i < r.grid.knotCount(); ++i)
            if (r.grid.validity()[i]) knotOf.push_back(std::uint32_t(i));
        const std::string sf = formatScalarFieldPly(r.grid, {}, PlyEncoding::Ascii);
        std::vector<Eigen::Vector3d> xyz;
        auto sfFaces = asciiPlyFaces(sf, knotOf.size(), &xyz);
        ASSERT_EQ(sfFaces.size(), r.quads.size());
        for (auto& f : sfFaces) {
            for (auto& v : f) {
                ASSERT_LT(v, knotOf.size());
                ASSERT_NEAR(xyz[v].x(), r.grid.positions()[knotOf[v]].x(), 1e-3);
                v = knotOf[v];
            }
        }
        EXPECT_EQ(facingTheSensor(r.grid, sfFaces), sfFaces.size());
    }
}

TEST(FaceOrientation, MeshPlyReaderStoresTheWindingOfTheFileAndAutoWithoutQuads) {
    QuadGrid g(2, 3);
    for (int c = 0; c < 3; ++c) {
        g.setKnot(0, c, Eigen::Vector3f(float(c), 0, 10));
        g.setKnot(1, c, Eigen::Vector3f(float(c), 1, 10));
    }
    MeshPlyWriteOptions ascii;
    ascii.encoding = PlyEncoding::Ascii;
    for (const FaceWinding w : {FaceWinding::Forward, FaceWinding::Reversed}) {
        g.setFaceWinding(w);
        const std::string t = formatMeshPly(g, {}, ascii);
        EXPECT_EQ(t.substr(t.size() - 20), w == FaceWinding::Forward ? "4 0 1 4 3\n4 1 2 5 4\n" : "4 0 3 4 1\n4 1 4 5 2\n");
        EXPECT_EQ(parseMeshPly(t, "w.ply").grid.storedFaceWinding(), w);
    }
    g.invalidate(0, 1);  // no valid cell: no faces, nothing to keep
    EXPECT_EQ(parseMeshPly(formatMeshPly(g, {}, ascii), "none.ply").grid.storedFaceWinding(), FaceWinding::Auto);
}

TEST(FaceOrientation, RangeGridsFaceTheirViewpointWhicheverWayTheirRowsRun) {
    // An organized grid of the plane z = 100 seen from the origin (the rows' laser origins are
    // the range camera's viewpoint, here the default (0, 0, 0)); rows along +y or -y.
    for (const double rowStep : {1.0, -1.0}) {
        SCOPED_TRACE(rowStep);
        ScanPass pass;
        pass.gridCols = 30;
        for (int r = 0; r < 20; ++r) {
            Scanline l;
            l.id = r;
            for (int c = 0; c < 30; ++c) l.points.emplace_back(float(c - 15), float(rowStep * (r - 10)), 100.0f);
            pass.lines.push_back(l);
        }
        const MeshResult m = meshPass(pass, MesherParams{});
        ASSERT_EQ(m.quads.size(), std::size_t(19 * 29));
        EXPECT_EQ(facingTheSensor(m.grid, m.quads), m.quads.size());
        EXPECT_EQ(facingTheSensor(m.grid, triangulateGrid(m.grid)), std::size_t(2 * 19 * 29));
        // A winding normal of -z: towards the viewpoint below the plane.
        const auto& q = m.quads.front();
        const Eigen::Vector3d n = polygonNormal({m.grid.positions()[q[0]].cast<double>(), m.grid.positions()[q[1]].cast<double>(),
                                                 m.grid.positions()[q[2]].cast<double>(), m.grid.positions()[q[3]].cast<double>()});
        EXPECT_LT(n.normalized().z(), -0.999);
    }
}

TEST(FaceOrientation, StoredWindingWinsAndAGridWithoutValidCellsKeepsTheGridOrder) {
    QuadGrid empty(3, 3);
    EXPECT_EQ(decideFaceWinding(empty), FaceWinding::Forward);
    EXPECT_EQ(faceWinding(empty), FaceWinding::Forward);
    EXPECT_EQ(decideFaceWinding(QuadGrid()), FaceWinding::Forward);
    // Plane z = 100 with columns along +x and rows along +y: the grid order's normal is +z, away
    // from the viewpoint at the origin, so the vote reverses it, unless a winding is stored.
    QuadGrid g(2, 2);
    for (int r = 0; r < 2; ++r)
        for (int c = 0; c < 2; ++c) g.setKnot(r, c, Eigen::Vector3f(float(c), float(r), 100.0f));
    EXPECT_EQ(faceWinding(g), FaceWinding::Reversed);
    EXPECT_EQ(quadFaces(g).front(), (std::array<std::uint32_t, 4>{0, 2, 3, 1}));
    g.setFaceWinding(FaceWinding::Forward);
    EXPECT_EQ(faceWinding(g), FaceWinding::Forward);
    EXPECT_EQ(quadFaces(g).front(), (std::array<std::uint32_t, 4>{0, 1, 3, 2}));
    g.reset(2);
    EXPECT_EQ(g.storedFaceWinding(), FaceWinding::Auto);
}
