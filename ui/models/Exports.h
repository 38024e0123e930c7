#pragma once
/// \file Exports.h
/// File > Export: meshes, fitted surfaces, curvature PLY. Plain functions over core/io and
/// core/nurbs writers; errors are qs::FormatError / InvalidArgument naming the file and reason
/// (the window shows them in a message box).

#include "core/analysis/CurvatureField.h"
#include "core/mesh/QuadGrid.h"
#include "core/nurbs/SurfaceFit.h"

#include <string>

namespace qs::ui {

/// By extension (case-insensitive): .ply (quad mesh PLY, every knot, binary), .stl (binary,
/// triangulated) or .obj (triangulated): core/io/MeshFileWriter.h writeMeshFile. FormatError
/// naming the path for any other extension ("unknown extension") or an I/O error.
void exportMesh(const QuadGrid& grid, const std::string& path);

/// Mesh PLY with the extra per-knot scalars K, H, k1, k2 of `field` (rows x cols of the grid;
/// NaN where the field is invalid). InvalidArgument when the field does not match the grid.
void exportCurvaturePly(const QuadGrid& grid, const CurvatureField& field, const std::string& path);

/// Fitted surface as JSON (core/nurbs/SurfaceJson.h writeSurfaceFile).
void exportSurfaceJson(const SurfaceFit& fit, const std::string& path);

}  // namespace qs::ui
