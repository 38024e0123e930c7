#include "core/io/IgesWriter.h"

#include "core/common/Error.h"
#include "core/common/Format.h"
#include "core/io/FileBytes.h"

#include <cmath>
#include <cstdio>
#include <ctime>

namespace qs {
namespace {

/// A real with 17 significant digits, always with a decimal point ("1.0", "2.5E-07").
std::string real(double v) {
    std::string s = formatNumber(v, 17);
    for (char& c : s)
        if (c == 'e') c = 'E';
    if (s.find('.') == std::string::npos) {
        const std::size_t e = s.find('E');
        s.insert(e == std::string::npos ? s.size() : e, ".0");
    }
    return s;
}

std::string hollerith(const std::string& s) { return std::to_string(s.size()) + "H" + s; }

void checkText(const std::string& s, const char* what, std::size_t maxLen) {
    if (s.size() > maxLen) throw InvalidArgument(std::string("writeIges: ") + what + " longer than " + std::to_string(maxLen) + " characters");
    for (char c : s)
        if (c < 32 || c > 126)
            throw InvalidArgument(std::string("writeIges: ") + what + " contains a non-printable character");
}

/// Appends the 80-column records of one section: data padded to `width` columns, then (P only)
/// the DE pointer in columns 66-72, the section letter in 73 and the sequence number in 74-80.
class Section {
public:
    Section(char letter, std::size_t width) : m_letter(letter), m_width(width) {}
    void line(const std::string& data, int dePointer = 0) {
        std::string l = data;
        l.resize(m_width, ' ');
        if (m_letter == 'P') {
            char de[16];
            std::snprintf(de, sizeof de, " %7d", dePointer);
            l += de;
        }
        l.resize(72, ' ');
        char tail[16];
        std::snprintf(tail, sizeof tail, "%c%7d\n", m_letter, ++m_count);
        m_text += l + tail;
    }
    /// Packs tokens ("a," "b," ... "z;") into lines without splitting a token.
    void tokens(const std::vector<std::string>& toks, int dePointer = 0) {
        std::string cur;
        for (std::size_t i = 0; i < toks.size(); ++i) {
            const std::string t = toks[i] + (i + 1 < toks.size() ? "," : ";");
            if (t.size() > m_width) throw InvalidArgument("writeIges: parameter \"" + toks[i] + "\" does not fit a record");
            if (cur.size() + t.size() > m_width) {
                line(cur, dePointer);
                cur.clear();
            }
            cur += t;
        }
        if (!cur.empty()) line(cur, dePointer);
    }
    int count() const noexcept { return m_count; }
    const std::string& text() const noexcept { return m_text; }

private:
    char m_letter;
    std::size_t m_width;
    int m_count = 0;
    std::string m_text;
};

std::string field8(const std::string& s) {
    std::string r(8 - std::min<std::size_t>(8, s.size()), ' ');
    return r + s.substr(0, 8);
}
std::string field8(int v) { return field8(std::to_string(v)); }

bool polesEqual(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double scale) {
    return (a - b).norm() <= 1e-12 * scale;
}

std::vector<std::string> surfaceParameters(const NurbsSurface& s, double zeroWeight) {
    const int nu = s.poleCountU(), nv = s.poleCountV();
    double scale = 1.0;
    for (const auto& p : s.poles()) scale = std::max(scale, p.cwiseAbs().maxCoeff());
    bool closedU = true, closedV = true, polynomial = true;
    for (int j = 0; j < nv; ++j) closedU = closedU && polesEqual(s.pole(0, j), s.pole(nu - 1, j), scale);
    for (int i = 0; i < nu; ++i) closedV = closedV && polesEqual(s.pole(i, 0), s.pole(i, nv - 1), scale);
    const double w0 = s.weight(0, 0);
    for (int i = 0; i < nu; ++i)
        for (int j = 0; j < nv; ++j) polynomial = polynomial && s.weight(i, j) == w0 && w0 > 0.0;
    std::vector<std::string> t{"128", std::to_string(nu - 1), std::to_string(nv - 1), std::to_string(s.degreeU()),
                               std::to_string(s.degreeV()), closedU ? "1" : "0", closedV ? "1" : "0",
                               polynomial ? "1" : "0", "0", "0"};
    for (double k : s.knotsU().knots()) t.push_back(real(k));
    for (double k : s.knotsV().knots()) t.push_back(real(k));
    for (int j = 0; j < nv; ++j)
        for (int i = 0; i < nu; ++i) {
            const double w = s.weight(i, j);
            t.push_back(real(w > 0.0 ? w : zeroWeight));
        }
    for (int j = 0; j < nv; ++j)
        for (int i = 0; i < nu; ++i)
            for (int k = 0; k < 3; ++k) t.push_back(real(s.pole(i, j)[k]));
    t.push_back(real(s.knotsU().first()));
    t.push_back(real(s.knotsU().last()));
    t.push_back(real(s.knotsV().first()));
    t.push_back(real(s.knotsV().last()));
    return t;
}

std::string nowStamp() {
    const std::time_t t = std::time(nullptr);
    std::tm tm{};
    gmtime_r(&t, &tm);
    char b[32];
    std::strftime(b, sizeof b, "%Y%m%d.%H%M%S", &tm);
    return b;
}

}  // namespace

std::size_t zeroWeightCount(const NurbsSurface& s) noexcept {
    std::size_t n = 0;
    for (const auto& pw : s.homogeneousPoles()) n += pw[3] > 0.0 ? 0 : 1;
    return n;
}

std::string formatIges(const std::vector<NurbsSurface>& surfaces, const IgesWriteParams& p) {
    if (surfaces.empty()) throw InvalidArgument("writeIges: no surface to write");
    if (!(p.zeroWeightReplacement >= 0.0) || !std::isfinite(p.zeroWeightReplacement))
        throw InvalidArgument("writeIges: zeroWeightReplacement must be finite and >= 0, got " +
                              formatNumber(p.zeroWeightReplacement, 6));
    checkText(p.fileName, "file name", 60);
    checkText(p.author, "author", 60);
    checkText(p.organisation, "organisation", 60);
    checkText(p.label, "label", 7);
    const std::string stamp = p.timestamp.empty() ? nowStamp() : p.timestamp;
    checkText(stamp, "timestamp", 15);
    double maxCoord = 0.0;
    for (std::size_t k = 0; k < surfaces.size(); ++k) {
        const NurbsSurface& s = surfaces[k];
        if (s.empty()) throw InvalidArgument("writeIges: surface " + std::to_string(k) + " is empty");
        const std::size_t zeros = zeroWeightCount(s);
        if (zeros > 0 && p.zeroWeightReplacement == 0.0) {
            for (int i = 0; i < s.poleCountU(); ++i)
                for (int j = 0; j < s.poleCountV(); ++j)
                    if (!(s.weight(i, j) > 0.0))
                        throw InvalidArgument("writeIges: surface " + std::to_string(k) + " has " + std::to_string(zeros) +
                                              " zero-weight (dummy) poles, the first at (" + std::to_string(i) + ", " +
                                              std::to_string(j) + "); IGES needs weights > 0: set zeroWeightReplacement "
                                              "(e.g. 1e-6) to export them with that weight");
        }
        for (const auto& pole : s.poles()) maxCoord = std::max(maxCoord, pole.cwiseAbs().maxCoeff());
    }

    Section start('S', 72), global('G', 72), dir('D', 72), par('P', 64);
    start.line("QuadScan NURBS surface export (IGES 5.3, entity 128 rational B-spline surface)");
    start.line("units mm; " + std::to_string(surfaces.size()) + " surface(s)");
    global.tokens({"1H,", "1H;", hollerith("QuadScan"), hollerith(p.fileName), hollerith("QuadScan"),
                   hollerith("quadscan-cli"), "32", "38", "6", "308", "15", hollerith("QuadScan"), "1.0", "2",
                   hollerith("MM"), "1", "1.0", hollerith(stamp), "1.0E-9", real(maxCoord > 0 ? maxCoord : 1.0),
                   hollerith(p.author), hollerith(p.organisation), "11", "0", hollerith(stamp)});
    for (std::size_t k = 0; k < surfaces.size(); ++k) {
        const int de = 2 * int(k) + 1;  // sequence number of this entity's first DE record
        const int first = par.count() + 1;
        par.tokens(surfaceParameters(surfaces[k], p.zeroWeightReplacement), de);
        const int lines = par.count() - first + 1;
        const std::string label = p.label.empty() ? "" : surfaces.size() == 1 ? p.label : p.label + std::to_string(k + 1);
        dir.line(field8(128) + field8(first) + field8(0) + field8(0) + field8(0) + field8(0) + field8(0) + field8(0) +
                 "00000000");
        dir.line(field8(128) + field8(0) + field8(0) + field8(lines) + field8(0) + field8("") + field8("") +
                 field8(label) + field8(0));
    }
    char term[80];
    std::snprintf(term, sizeof term, "S%7dG%7dD%7dP%7d", start.count(), global.count(), dir.count(), par.count());
    Section t('T', 72);
    t.line(term);
    return start.text() + global.text() + dir.text() + par.text() + t.text();
}

void writeIges(const std::vector<NurbsSurface>& surfaces, const std::string& path, const IgesWriteParams& params) {
    writeFileBytes(path, formatIges(surfaces, params));
}

}  // namespace qs
