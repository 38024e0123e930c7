#pragma once
/// \file TransformFile.h
/// Rigid transforms as text files for the CLI (register --init/--out, merge --transforms): a 4 x 4
/// row-major matrix as 4 lines of 4 numbers (blank lines ignored), last row 0 0 0 1.

#include <Eigen/Geometry>

#include <string>

namespace qs::cli {

/// Reads a rigid motion. Throws FormatError naming the file and line for a missing file, a line that
/// is not 4 finite numbers, fewer than 4 lines, a last row other than 0 0 0 1, or an upper-left block
/// that is not a rotation (|R^T R - I| > 1e-4 or det < 0); the rotation is re-orthonormalised.
Eigen::Isometry3d readRigidTransform(const std::string& path);
/// Writes t with 17 significant digits; FormatError when the file cannot be written.
void writeRigidTransform(const std::string& path, const Eigen::Isometry3d& t);

}  // namespace qs::cli
