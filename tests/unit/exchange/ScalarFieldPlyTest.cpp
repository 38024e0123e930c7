// The scalar-field PLY for CloudCompare/MeshLab: valid knots only, scalar_<name> vertex properties, quads.

#include "core/io/PlyBodyReader.h"
#include "core/io/PlyCloud.h"
#include "core/io/PlyHeader.h"
#include "core/io/ScalarFieldPly.h"

#include "ExchangeTestUtil.h"

#include <gtest/gtest.h>

namespace qs {
namespace {

TEST(ScalarFieldPly, ValidKnotsScalarPrefixAndQuadsInBothEncodings) {
    QuadGrid g(3, 4);
    std::vector<float> k(12), h(12);
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 4; ++c) {
            k[g.index(r, c)] = float(r * 10 + c);
            h[g.index(r, c)] = -0.5f * float(c);
            if (!(r == 1 && c == 3)) g.setKnot(r, c, Eigen::Vector3f(float(c), float(r), 0.5f), 0.75f);
        }
    for (PlyEncoding e : {PlyEncoding::Ascii, PlyEncoding::BinaryLittleEndian}) {
        const std::string bytes = formatScalarFieldPly(g, {{"K", k}, {"H", h}}, e);
        const PlyHeader hd = parsePlyHeader(bytes, "s.ply");
        const PlyElement& v = hd.elements.at(0);
        ASSERT_EQ(v.count, 11u) << "the invalid knot is left out";
        ASSERT_EQ(v.properties.size(), 6u);
        EXPECT_EQ(v.properties[3].name, "scalar_weight");
        EXPECT_EQ(v.properties[4].name, "scalar_K");
        EXPECT_EQ(v.properties[5].name, "scalar_H");
        EXPECT_EQ(hd.elements.at(1).count, 4u) << "6 cells, 2 touch the invalid knot";
        // Vertex 0 is knot (0, 0): weight 0.75, K = 0.
        PlyBodyReader rd(bytes, hd, "s.ply");
        rd.beginElement(v);
        rd.beginRow(0);
        for (int i = 0; i < 3; ++i) (void)rd.scalar(PlyType::Float32);
        EXPECT_EQ(rd.scalar(PlyType::Float32), 0.75);
        EXPECT_EQ(rd.scalar(PlyType::Float32), 0.0) << "K of vertex 0";
        const CloudMesh m = parsePlyCloud(bytes, "s.ply");
        EXPECT_EQ(m.pointCount(), 11u);
        EXPECT_EQ(m.triangles.size(), 8u);
        EXPECT_EQ(m.points[7], Eigen::Vector3f(0, 2, 0.5f)) << "knot (2, 0): knots 0..6 valid, (1, 3) skipped";
    }
    exchangetest::expectError<InvalidArgument>([&] { (void)formatScalarFieldPly(g, {{"1K", k}}); }, {"bad scalar name \"1K\""});
    exchangetest::expectError<InvalidArgument>([&] { (void)formatScalarFieldPly(g, {{"K", {1.0f}}}); }, {"scalar K has 1 values", "12 knots"});
}

}  // namespace
}  // namespace qs
