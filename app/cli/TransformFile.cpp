#include "app/cli/TransformFile.h"

#include "core/common/Error.h"

#include <cmath>
#include <fstream>
#include <iomanip>
#include <sstream>

namespace qs::cli {

Eigen::Isometry3d readRigidTransform(const std::string& path) {
    std::ifstream in(path);
    if (!in) throw FormatError(path, "", "cannot open the transform file");
    Eigen::Matrix4d m;
    std::string line;
    int row = 0, lineNo = 0;
    while (row < 4 && std::getline(in, line)) {
        ++lineNo;
        if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
        std::istringstream ls(line);
        for (int c = 0; c < 4; ++c)
            if (!(ls >> m(row, c)) || !std::isfinite(m(row, c)))
                throw FormatError(path, "line " + std::to_string(lineNo),
                                  "expected 4 finite numbers (row " + std::to_string(row + 1) + " of a 4 x 4 matrix), got '" + line + "'");
        std::string extra;
        if (ls >> extra) throw FormatError(path, "line " + std::to_string(lineNo), "more than 4 numbers in '" + line + "'");
        ++row;
    }
    if (row < 4) throw FormatError(path, "", "expected 4 lines of 4 numbers, found " + std::to_string(row));
    if ((m.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).cwiseAbs().maxCoeff() > 1e-9)
        throw FormatError(path, "line 4", "the last row must be 0 0 0 1 (a rigid motion)");
    const Eigen::Matrix3d r = m.topLeftCorner<3, 3>();
    const double orth = (r.transpose() * r - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
    if (orth > 1e-4 || r.determinant() < 0.0)
        throw FormatError(path, "", "the upper-left 3 x 3 block is not a rotation (|R^T R - I| = " + std::to_string(orth) +
                                        ", det = " + std::to_string(r.determinant()) + ")");
    Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
    t.linear() = Eigen::Quaterniond(r).normalized().toRotationMatrix();
    t.translation() = m.topRightCorner<3, 1>();
    return t;
}

void writeRigidTransform(const std::string& path, const Eigen::Isometry3d& t) {
    std::ofstream out(path);
    if (!out) throw FormatError(path, "", "cannot create the transform file");
    out << std::setprecision(17);
    for (int r = 0; r < 4; ++r) out << t.matrix()(r, 0) << ' ' << t.matrix()(r, 1) << ' ' << t.matrix()(r, 2) << ' ' << t.matrix()(r, 3) << '\n';
    if (!out) throw FormatError(path, "", "write failed");
}

}  // namespace qs::cli
