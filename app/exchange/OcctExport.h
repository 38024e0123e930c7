#pragma once
/// \file OcctExport.h
/// NURBS surfaces to and from CAD files through OpenCASCADE (OCCT 7.6, Debian's libocct-*):
/// STEP (AP214, one untrimmed B-spline face per surface: Geom_BSplineSurface -> BRepBuilderAPI_MakeFace
/// -> STEPControl_Writer) and read-back of the B-spline surfaces of a STEP or IGES file
/// (STEPControl_Reader / IGESControl_Reader), used by the round-trip tests and `export --verify`.
/// No OCCT type appears in this header. Built without OCCT (QS_HAVE_OCCT undefined), every
/// function except occtAvailable() throws qs::Error("... built without OpenCASCADE ...").

#include "core/nurbs/NurbsSurface.h"

#include <string>
#include <vector>

namespace qs::exchange {

/// True when this build links OpenCASCADE.
bool occtAvailable() noexcept;
/// "OpenCASCADE 7.6.3" or "none".
std::string occtVersion();

struct StepWriteParams {
    /// As IgesWriteParams::zeroWeightReplacement: OCCT needs weights > 0; 0 = refuse a surface with
    /// zero-weight (dummy) poles (InvalidArgument), > 0 = write them with this weight.
    double zeroWeightReplacement = 0.0;
    /// Name of each face's product/shape in the STEP file (AP214 product name).
    std::string productName = "QuadScan surface";
};

/// Writes the surfaces (mm) as a STEP AP214 file: one face per surface, grouped in a compound when
/// there are several. Throws InvalidArgument for an empty list or a zero weight (see params),
/// FormatError naming the path when OCCT cannot write it.
void writeStep(const std::vector<NurbsSurface>& surfaces, const std::string& path, const StepWriteParams& params = {});

/// Every B-spline surface in a STEP (.step/.stp) or IGES (.igs/.iges) file, read through OCCT,
/// in file order, as NurbsSurface (OCCT's knots/multiplicities flattened, poles 0-based, u first),
/// in mm. Throws FormatError naming the path when OCCT cannot read the file or the extension is
/// neither, or a face's surface is not a B-spline surface (naming its OCCT type).
std::vector<NurbsSurface> readCadSurfaces(const std::string& path);

}  // namespace qs::exchange
