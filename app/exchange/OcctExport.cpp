#include "app/exchange/OcctExport.h"

#include "core/common/Error.h"
#include "core/common/Format.h"

#include <algorithm>
#include <cctype>

#ifdef QS_HAVE_OCCT
#include <BRepBuilderAPI_MakeFace.hxx>
#include <BRep_Builder.hxx>
#include <BRep_Tool.hxx>
#include <Geom_BSplineSurface.hxx>
#include <Geom_RectangularTrimmedSurface.hxx>
#include <IFSelect_ReturnStatus.hxx>
#include <IGESControl_Reader.hxx>
#include <Interface_Static.hxx>
#include <Message.hxx>
#include <Message_Messenger.hxx>
#include <STEPControl_Reader.hxx>
#include <STEPControl_Writer.hxx>
#include <Standard_Failure.hxx>
#include <Standard_Version.hxx>
#include <TColStd_Array1OfInteger.hxx>
#include <TColStd_Array1OfReal.hxx>
#include <TColStd_Array2OfReal.hxx>
#include <TColgp_Array2OfPnt.hxx>
#include <TopExp_Explorer.hxx>
#include <TopoDS.hxx>
#include <TopoDS_Compound.hxx>
#include <TopoDS_Face.hxx>
#endif

namespace qs::exchange {

namespace {

std::string lowerExtension(const std::string& path) {
    const std::size_t dot = path.find_last_of('.');
    const std::size_t slash = path.find_last_of('/');
    if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return "";
    std::string e = path.substr(dot + 1);
    for (char& c : e) c = char(std::tolower(static_cast<unsigned char>(c)));
    return e;
}

[[maybe_unused]] void checkWeights(const std::vector<NurbsSurface>& surfaces, double replacement) {
    if (surfaces.empty()) throw InvalidArgument("writeStep: no surface to write");
    if (!(replacement >= 0.0) || !std::isfinite(replacement))
        throw InvalidArgument("writeStep: zeroWeightReplacement must be finite and >= 0, got " + formatNumber(replacement, 6));
    for (std::size_t k = 0; k < surfaces.size(); ++k) {
        const NurbsSurface& s = surfaces[k];
        if (s.empty()) throw InvalidArgument("writeStep: surface " + std::to_string(k) + " is empty");
        if (replacement > 0.0) continue;
        for (int i = 0; i < s.poleCountU(); ++i)
            for (int j = 0; j < s.poleCountV(); ++j)
                if (!(s.weight(i, j) > 0.0))
                    throw InvalidArgument("writeStep: surface " + std::to_string(k) + " has zero-weight (dummy) poles, the "
                                          "first at (" + std::to_string(i) + ", " + std::to_string(j) +
                                          "); STEP needs weights > 0: set zeroWeightReplacement (e.g. 1e-6) to export them");
    }
}

#ifdef QS_HAVE_OCCT

/// Flat knots -> OCCT's distinct knots + multiplicities.
void splitKnots(const std::vector<double>& flat, TColStd_Array1OfReal& knots, TColStd_Array1OfInteger& mults, int& n) {
    std::vector<double> k;
    std::vector<int> m;
    for (double x : flat) {
        if (!k.empty() && x == k.back()) ++m.back();
        else {
            k.push_back(x);
            m.push_back(1);
        }
    }
    n = int(k.size());
    knots.Resize(1, n, false);
    mults.Resize(1, n, false);
    for (int i = 0; i < n; ++i) {
        knots(i + 1) = k[std::size_t(i)];
        mults(i + 1) = m[std::size_t(i)];
    }
}

Handle(Geom_BSplineSurface) toOcct(const NurbsSurface& s, double zeroWeight) {
    const int nu = s.poleCountU(), nv = s.poleCountV();
    TColgp_Array2OfPnt poles(1, nu, 1, nv);
    TColStd_Array2OfReal weights(1, nu, 1, nv);
    for (int i = 0; i < nu; ++i)
        for (int j = 0; j < nv; ++j) {
            const Eigen::Vector3d& p = s.pole(i, j);
            poles(i + 1, j + 1) = gp_Pnt(p.x(), p.y(), p.z());
            const double w = s.weight(i, j);
            weights(i + 1, j + 1) = w > 0.0 ? w : zeroWeight;
        }
    TColStd_Array1OfReal ku(1, 1), kv(1, 1);
    TColStd_Array1OfInteger mu(1, 1), mv(1, 1);
    int n = 0;
    splitKnots(s.knotsU().knots(), ku, mu, n);
    splitKnots(s.knotsV().knots(), kv, mv, n);
    return new Geom_BSplineSurface(poles, weights, ku, kv, mu, mv, s.degreeU(), s.degreeV(), false, false);
}

std::vector<double> flatKnots(const TColStd_Array1OfReal& knots, const TColStd_Array1OfInteger& mults) {
    std::vector<double> f;
    for (int i = knots.Lower(); i <= knots.Upper(); ++i)
        for (int m = 0; m < mults(i); ++m) f.push_back(knots(i));
    return f;
}

NurbsSurface fromOcct(Handle(Geom_BSplineSurface) b, const std::string& path, int face) {
    // OCCT's IGES reader makes a surface flagged closed (PROP1/PROP2) periodic; the clamped form
    // of the same geometry is what QuadScan stores.
    if (b->IsUPeriodic() || b->IsVPeriodic()) {
        b = Handle(Geom_BSplineSurface)::DownCast(b->Copy());
        if (b->IsUPeriodic()) b->SetUNotPeriodic();
        if (b->IsVPeriodic()) b->SetVNotPeriodic();
        // SetUNotPeriodic leaves unclamped end knots; segmenting to the domain clamps them
        // (end knots of multiplicity degree + 1) without changing the geometry.
        double u0, u1, v0, v1;
        b->Bounds(u0, u1, v0, v1);
        b->Segment(u0, u1, v0, v1);
    }
    const int nu = b->NbUPoles(), nv = b->NbVPoles();
    TColStd_Array1OfReal ku(1, b->NbUKnots()), kv(1, b->NbVKnots());
    TColStd_Array1OfInteger mu(1, b->NbUKnots()), mv(1, b->NbVKnots());
    b->UKnots(ku);
    b->VKnots(kv);
    b->UMultiplicities(mu);
    b->VMultiplicities(mv);
    std::vector<Eigen::Vector3d> poles(std::size_t(nu) * std::size_t(nv));
    std::vector<double> weights(poles.size(), 1.0);
    for (int i = 0; i < nu; ++i)
        for (int j = 0; j < nv; ++j) {
            const gp_Pnt p = b->Pole(i + 1, j + 1);
            poles[std::size_t(i) * std::size_t(nv) + std::size_t(j)] = Eigen::Vector3d(p.X(), p.Y(), p.Z());
            weights[std::size_t(i) * std::size_t(nv) + std::size_t(j)] = b->Weight(i + 1, j + 1);
        }
    try {
        return NurbsSurface(KnotVector(b->UDegree(), flatKnots(ku, mu), "u knots"),
                            KnotVector(b->VDegree(), flatKnots(kv, mv), "v knots"), std::move(poles), std::move(weights));
    } catch (const InvalidArgument& e) {
        throw FormatError(path, "face " + std::to_string(face), std::string("B-spline surface not representable: ") + e.what());
    }
}

/// OCCT prints its transfer statistics to stdout by default; keep the CLI's stdout (JSON) clean.
void silenceOcct() {
    static const bool done = [] {
        Message::DefaultMessenger()->RemovePrinters(STANDARD_TYPE(Message_Printer));
        return true;
    }();
    (void)done;
}

#endif  // QS_HAVE_OCCT

[[noreturn, maybe_unused]] void noOcct(const char* what) {
    throw Error(std::string(what) + ": quadscan was built without OpenCASCADE (install libocct-data-exchange-dev "
                                    "and reconfigure); IGES export (.igs/.iges) works without it");
}

}  // namespace

bool occtAvailable() noexcept {
#ifdef QS_HAVE_OCCT
    return true;
#else
    return false;
#endif
}

std::string occtVersion() {
#ifdef QS_HAVE_OCCT
    return std::string("OpenCASCADE ") + OCC_VERSION_COMPLETE;
#else
    return "none";
#endif
}

void writeStep(const std::vector<NurbsSurface>& surfaces, const std::string& path, const StepWriteParams& params) {
#ifdef QS_HAVE_OCCT
    checkWeights(surfaces, params.zeroWeightReplacement);
    silenceOcct();
    try {
        STEPControl_Writer writer;
        Interface_Static::SetCVal("write.step.unit", "MM");
        Interface_Static::SetCVal("write.step.product.name", params.productName.c_str());
        BRep_Builder builder;
        TopoDS_Compound compound;
        builder.MakeCompound(compound);
        for (std::size_t k = 0; k < surfaces.size(); ++k) {
            const Handle(Geom_BSplineSurface) b = toOcct(surfaces[k], params.zeroWeightReplacement);
            BRepBuilderAPI_MakeFace mf(b, 1e-7);
            if (!mf.IsDone())
                throw FormatError(path, "surface " + std::to_string(k), "OpenCASCADE could not make a face of the surface");
            if (surfaces.size() == 1) {
                if (writer.Transfer(mf.Face(), STEPControl_AsIs) != IFSelect_RetDone)
                    throw FormatError(path, "", "OpenCASCADE could not transfer the face to STEP");
            } else {
                builder.Add(compound, mf.Face());
            }
        }
        if (surfaces.size() > 1 && writer.Transfer(compound, STEPControl_AsIs) != IFSelect_RetDone)
            throw FormatError(path, "", "OpenCASCADE could not transfer the faces to STEP");
        if (writer.Write(path.c_str()) != IFSelect_RetDone)
            throw FormatError(path, "", "OpenCASCADE could not write the STEP file (directory missing or not writable?)");
    } catch (const Standard_Failure& f) {
        throw FormatError(path, "", std::string("OpenCASCADE failed: ") + f.GetMessageString());
    }
#else
    (void)surfaces;
    (void)path;
    (void)params;
    noOcct("writeStep");
#endif
}

std::vector<NurbsSurface> readCadSurfaces(const std::string& path) {
    const std::string ext = lowerExtension(path);
    const bool step = ext == "step" || ext == "stp";
    const bool iges = ext == "igs" || ext == "iges";
    if (!step && !iges) throw FormatError(path, "", "expected a .step, .stp, .igs or .iges file, got extension '" + ext + "'");
#ifdef QS_HAVE_OCCT
    silenceOcct();
    std::vector<NurbsSurface> out;
    try {
        TopoDS_Shape shape;
        if (step) {
            STEPControl_Reader r;
            if (r.ReadFile(path.c_str()) != IFSelect_RetDone) throw FormatError(path, "", "OpenCASCADE could not read the STEP file");
            r.TransferRoots();
            shape = r.OneShape();
        } else {
            IGESControl_Reader r;
            if (r.ReadFile(path.c_str()) != IFSelect_RetDone) throw FormatError(path, "", "OpenCASCADE could not read the IGES file");
            r.TransferRoots();
            shape = r.OneShape();
        }
        int face = 0;
        for (TopExp_Explorer ex(shape, TopAbs_FACE); ex.More(); ex.Next(), ++face) {
            Handle(Geom_Surface) g = BRep_Tool::Surface(TopoDS::Face(ex.Current()));
            if (auto t = Handle(Geom_RectangularTrimmedSurface)::DownCast(g)) g = t->BasisSurface();
            const Handle(Geom_BSplineSurface) b = Handle(Geom_BSplineSurface)::DownCast(g);
            if (b.IsNull())
                throw FormatError(path, "face " + std::to_string(face),
                                  std::string("surface of type ") + (g.IsNull() ? "null" : g->DynamicType()->Name()) +
                                      " is not a B-spline surface");
            out.push_back(fromOcct(b, path, face));
        }
    } catch (const Standard_Failure& f) {
        throw FormatError(path, "", std::string("OpenCASCADE failed: ") + f.GetMessageString());
    }
    if (out.empty()) throw FormatError(path, "", "OpenCASCADE found no face in the file");
    return out;
#else
    noOcct("readCadSurfaces");
#endif
}

}  // namespace qs::exchange
