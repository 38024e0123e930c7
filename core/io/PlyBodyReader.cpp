#include "core/io/PlyBodyReader.h"

#include "core/common/Error.h"
#include "core/io/TextCursor.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <utility>

namespace qs {
namespace {

template <typename T>
T loadLe(const char* p, bool bigEndian) noexcept {
    unsigned char b[sizeof(T)];
    std::memcpy(b, p, sizeof(T));
    if (bigEndian)
        for (std::size_t i = 0; i < sizeof(T) / 2; ++i) std::swap(b[i], b[sizeof(T) - 1 - i]);
    T v;
    std::memcpy(&v, b, sizeof(T));
    return v;
}

}  // namespace

PlyBodyReader::PlyBodyReader(std::string_view bytes, const PlyHeader& header, std::string name)
    : m_bytes(bytes), m_name(std::move(name)), m_format(header.format), m_pos(header.bodyOffset),
      m_line(header.bodyFirstLine) {}

std::string PlyBodyReader::location() const {
    std::string s;
    if (m_element) s = "element " + m_element->name + " row " + std::to_string(m_row);
    if (m_format == PlyFormat::Ascii)
        s += (s.empty() ? "line " : " (line ") + std::to_string(m_rowLine) + (s.empty() ? "" : ")");
    else
        s += (s.empty() ? "byte offset " : " (byte offset ") + std::to_string(m_rowOffset) + (s.empty() ? "" : ")");
    return s;
}

void PlyBodyReader::fail(const std::string& message) const { throw FormatError(m_name, location(), message); }

void PlyBodyReader::beginElement(const PlyElement& e) {
    m_element = &e;
    m_row = 0;
    m_rowOffset = m_pos;
    m_rowLine = m_line;
    const std::size_t remaining = m_pos <= m_bytes.size() ? m_bytes.size() - m_pos : 0;
    // An ascii row needs at least one character and one separator per property (the last line
    // of the file may lack its newline, hence the + 1 below).
    const std::uint64_t perRow = m_format == PlyFormat::Ascii ? 2 * std::max<std::size_t>(1, e.properties.size())
                                                               : std::max<std::size_t>(1, e.minBinaryRowBytes());
    if (e.properties.empty() && e.count > 0)
        throw FormatError(m_name, "header line " + std::to_string(e.headerLine),
                          "element " + e.name + " has " + std::to_string(e.count) + " rows but no properties");
    if (e.count > (remaining + 1) / perRow)
        throw FormatError(m_name,
                          "element " + e.name +
                              (m_format == PlyFormat::Ascii ? " (line " + std::to_string(m_line) + ")"
                                                            : " (byte offset " + std::to_string(m_pos) + ")"),
                          "header announces " + std::to_string(e.count) + " rows (at least " +
                              std::to_string(perRow) + " bytes each) but only " + std::to_string(remaining) +
                              " bytes are left in the file (truncated file or wrong count)");
}

void PlyBodyReader::beginRow(std::uint64_t row) {
    m_row = row;
    m_rowOffset = m_pos;
    if (m_format != PlyFormat::Ascii) return;
    m_tokens.clear();
    m_tokenIndex = 0;
    TextCursor cur(m_bytes, m_pos, m_line, m_lineEnds);
    std::string_view line;
    for (;;) {
        if (!cur.nextLine(line)) {
            m_rowLine = m_line;
            fail("unexpected end of file: expected " + std::to_string(m_element->count) + " rows of element " +
                 m_element->name + " (truncated file or wrong count)");
        }
        TokenSplitter split(line);
        std::string_view t;
        while (split.next(t)) m_tokens.push_back(t);
        if (!m_tokens.empty()) break;  // blank lines between rows are tolerated
    }
    m_rowLine = cur.lineNumber();
    m_pos = cur.offset();
    m_line = cur.lineNumber() + 1;
    m_lineEnds = cur.lineEnds();
}

std::string_view PlyBodyReader::nextToken() {
    if (m_tokenIndex >= m_tokens.size())
        fail("too few values on the line: expected more after " + std::to_string(m_tokens.size()) + " value(s)");
    return m_tokens[m_tokenIndex++];
}

double PlyBodyReader::readBinary(PlyType t) {
    const std::size_t n = plyTypeSize(t);
    if (m_pos > m_bytes.size() || m_bytes.size() - m_pos < n)
        fail("unexpected end of file inside a row (truncated file or wrong count)");
    const char* p = m_bytes.data() + m_pos;
    m_pos += n;
    const bool be = m_format == PlyFormat::BinaryBigEndian;
    switch (t) {
        case PlyType::Int8: return double(loadLe<std::int8_t>(p, be));
        case PlyType::UInt8: return double(loadLe<std::uint8_t>(p, be));
        case PlyType::Int16: return double(loadLe<std::int16_t>(p, be));
        case PlyType::UInt16: return double(loadLe<std::uint16_t>(p, be));
        case PlyType::Int32: return double(loadLe<std::int32_t>(p, be));
        case PlyType::UInt32: return double(loadLe<std::uint32_t>(p, be));
        case PlyType::Float32: return double(loadLe<float>(p, be));
        case PlyType::Float64: return loadLe<double>(p, be);
    }
    return 0.0;
}

double PlyBodyReader::scalar(PlyType t) {
    if (m_format != PlyFormat::Ascii) return readBinary(t);
    const std::string_view tok = nextToken();
    if (plyTypeIsFloat(t)) {
        double v = 0.0;
        if (!parseDouble(tok, v)) fail("\"" + std::string(shortToken(tok)) + "\" is not a number");
        return v;
    }
    std::int64_t v = 0;
    if (!parseInt64(tok, v)) fail("\"" + std::string(shortToken(tok)) + "\" is not an integer");
    const double d = double(v);
    const double lo = t == PlyType::Int8 ? -128.0 : t == PlyType::Int16 ? -32768.0 : t == PlyType::Int32 ? -2147483648.0 : 0.0;
    const double hi = t == PlyType::Int8 ? 127.0 : t == PlyType::UInt8 ? 255.0 : t == PlyType::Int16 ? 32767.0
                    : t == PlyType::UInt16 ? 65535.0 : t == PlyType::Int32 ? 2147483647.0 : 4294967295.0;
    if (d < lo || d > hi)
        fail("value " + std::string(tok) + " is out of range for PLY type " + plyTypeName(t));
    return d;
}

std::uint64_t PlyBodyReader::listCount(PlyType t) {
    const double c = scalar(t);
    if (c < 0) fail("negative list length " + std::to_string(static_cast<long long>(c)));
    return static_cast<std::uint64_t>(c);
}

void PlyBodyReader::skip(const PlyProperty& p) {
    if (!p.isList) {
        if (m_format == PlyFormat::Ascii) (void)nextToken();
        else (void)readBinary(p.type);
        return;
    }
    const std::uint64_t n = listCount(p.countType);
    if (m_format == PlyFormat::Ascii) {
        if (n > m_tokens.size() - m_tokenIndex)
            fail("list " + p.name + " announces " + std::to_string(n) + " values but the line has only " +
                 std::to_string(m_tokens.size() - m_tokenIndex) + " left");
        m_tokenIndex += std::size_t(n);
        return;
    }
    const std::size_t sz = plyTypeSize(p.type);
    if (m_pos > m_bytes.size() || n > (m_bytes.size() - m_pos) / sz)
        fail("list " + p.name + " of " + std::to_string(n) + " values runs past the end of the file");
    m_pos += std::size_t(n) * sz;
}

void PlyBodyReader::skipRow(std::uint64_t row) {
    beginRow(row);
    for (const auto& p : m_element->properties) skip(p);
    endRow();
}

void PlyBodyReader::endRow() {
    if (m_format == PlyFormat::Ascii && m_tokenIndex != m_tokens.size())
        fail("too many values on the line: expected " + std::to_string(m_tokenIndex) + ", found " +
             std::to_string(m_tokens.size()) + " (wrong property count?)");
}

void PlyBodyReader::skipElement(const PlyElement& e) {
    beginElement(e);
    for (std::uint64_t r = 0; r < e.count; ++r) skipRow(r);
}

void PlyBodyReader::finish() {
    m_element = nullptr;
    if (m_format != PlyFormat::Ascii) return;
    TextCursor cur(m_bytes, m_pos, m_line, m_lineEnds);
    std::string_view line;
    while (cur.nextLine(line)) {
        std::string_view t;
        if (TokenSplitter(line).next(t)) {
            m_rowLine = cur.lineNumber();
            fail("unexpected data after the last element (\"" + std::string(shortToken(t)) +
                 "\"): wrong element count in the header?");
        }
    }
}

}  // namespace qs
