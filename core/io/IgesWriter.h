#pragma once
/// \file IgesWriter.h
/// IGES 5.3 output of NURBS surfaces as entity 128 (rational B-spline surface), written by
/// QuadScan itself (no CAD library): fixed 80-column records in the Start (S), Global (G),
/// Directory Entry (D, two records per entity), Parameter Data (P, columns 1-64 data, 66-72 the
/// entity's DE pointer) and Terminate (T) sections; reals with 17 significant digits, so every
/// double round-trips exactly. Units flag 2 (mm). Parameter order of entity 128 (IGES 5.3, 4.24):
/// K1 K2 M1 M2 PROP1..5, knots S (K1+M1+2) and T (K2+M2+2), weights and poles with the u index
/// varying fastest, then the domain U0 U1 V0 V1.

#include "core/nurbs/NurbsSurface.h"

#include <string>
#include <vector>

namespace qs {

struct IgesWriteParams {
    /// IGES requires weights > 0. A zero weight marks a dummy pole of a fitted surface (the surface
    /// is undefined where only dummy poles have influence). 0 (default): such a surface is refused
    /// with InvalidArgument. > 0: zero weights are written as this value (absolute; weights of
    /// QuadScan surfaces are ~1), so the CAD surface is defined everywhere and follows the dummy
    /// poles in the undefined region and almost exactly (to ~ this weight times the pole offset)
    /// the original surface elsewhere.
    double zeroWeightReplacement = 0.0;
    /// Global section texts (Hollerith strings; printable ASCII, at most 60 characters each).
    std::string fileName = "quadscan.igs";
    std::string author = "QuadScan";
    std::string organisation = "QuadScan";
    /// "YYYYMMDD.HHMMSS" for the file-creation and model dates; empty = the current UTC time.
    std::string timestamp;
    /// Entity labels (DE field 18, at most 8 characters), numbered per surface: LABEL1, LABEL2 ...
    /// when several surfaces are written. Empty = none.
    std::string label = "SURFACE";
};

/// The number of zero-weight poles of s.
std::size_t zeroWeightCount(const NurbsSurface& s) noexcept;

/// IGES text of the surfaces (one entity 128 each). Throws InvalidArgument for an empty list or
/// surface, a zero weight while zeroWeightReplacement is 0 (naming the pole (i, j) and how many),
/// a negative or non-finite replacement, or texts that do not fit.
std::string formatIges(const std::vector<NurbsSurface>& surfaces, const IgesWriteParams& params = {});
/// Writes formatIges to path; FormatError naming the path on I/O errors.
void writeIges(const std::vector<NurbsSurface>& surfaces, const std::string& path, const IgesWriteParams& params = {});

}  // namespace qs
