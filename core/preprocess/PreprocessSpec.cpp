#include "core/preprocess/PreprocessSpec.h"

#include "core/common/Error.h"
#include "core/common/Format.h"

#include <cmath>
#include <cstdlib>

namespace qs {

PreprocessParams parsePreprocessSpec(const std::string& spec) {
    PreprocessParams p;
    if (spec.empty() || spec == "none") return p;
    std::size_t b = 0;
    while (b <= spec.size()) {
        const std::size_t e = std::min(spec.find(',', b), spec.size());
        const std::string tok = spec.substr(b, e - b);
        const std::size_t eq = tok.find('=');
        const std::string key = tok.substr(0, eq);
        auto number = [&](double lo, bool strict, const char* what) {
            if (eq == std::string::npos)
                throw InvalidArgument("preprocess spec: '" + key + "' needs a value (" + key + "=NUMBER, " + what + ")");
            const std::string v = tok.substr(eq + 1);
            char* end = nullptr;
            const double x = std::strtod(v.c_str(), &end);
            if (v.empty() || *end != '\0' || !std::isfinite(x) || (strict ? !(x > lo) : !(x >= lo)))
                throw InvalidArgument("preprocess spec: bad value '" + v + "' for " + key + " (" + what + ")");
            return x;
        };
        if (key == "weights" && eq == std::string::npos) p.weights.enabled = true;
        else if (key == "outliers" && eq == std::string::npos) p.outliers.enabled = true;
        else if (key == "smooth") {
            p.smoothing.enabled = true;
            if (eq != std::string::npos) p.smoothing.toleranceMm = number(0.0, true, "a tolerance in mm > 0");
        } else if (key == "resample") {
            p.resample.enabled = true;
            if (eq != std::string::npos) p.resample.spacing = number(0.0, false, "a spacing in mm >= 0");
        } else if (key == "dev") p.resample.maxDeviationMm = number(0.0, true, "a deviation in mm > 0");
        else
            throw InvalidArgument("preprocess spec: unknown step '" + tok +
                                  "' (steps: weights, outliers, smooth[=TOL_MM], resample[=SPACING_MM], dev=MM, or none)");
        b = e + 1;
    }
    return p;
}

std::string preprocessSpecString(const PreprocessParams& p) {
    std::string s;
    auto add = [&](const std::string& t) { s += (s.empty() ? "" : ",") + t; };
    if (p.weights.enabled) add("weights");
    if (p.outliers.enabled) add("outliers");
    if (p.smoothing.enabled) add("smooth=" + formatNumber(p.smoothing.toleranceMm, 9));
    if (p.resample.enabled) {
        add("resample=" + formatNumber(p.resample.spacing, 9));
        add("dev=" + formatNumber(p.resample.maxDeviationMm, 9));
    }
    return s.empty() ? "none" : s;
}

}  // namespace qs
