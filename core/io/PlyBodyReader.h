#pragma once
/// \file PlyBodyReader.h
/// Reads the rows of PLY elements (ascii, binary little or big endian) value by value with bounds
/// checks, and builds error messages naming the element, the row and the line (ascii) or byte
/// offset (binary). Used by every PLY reader in core/io.

#include "core/io/PlyHeader.h"

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace qs {

class PlyBodyReader {
public:
    /// bytes: the whole file; header: parsePlyHeader(bytes, name); name: file name for messages.
    PlyBodyReader(std::string_view bytes, const PlyHeader& header, std::string name);

    /// Starts reading element e (elements must be read in file order). Throws FormatError if the
    /// rest of the file cannot hold e.count rows (so callers may reserve e.count safely).
    void beginElement(const PlyElement& e);
    /// Starts row `row` of the current element (ascii: takes the next line).
    void beginRow(std::uint64_t row);
    /// Next scalar property value, converted to double.
    double scalar(PlyType t);
    /// Next list length; throws if negative.
    std::uint64_t listCount(PlyType t);
    /// Skips the next property (scalar or whole list).
    void skip(const PlyProperty& p);
    /// Skips a whole row of the current element.
    void skipRow(std::uint64_t row);
    /// Ends the current row (ascii: the line must have no values left).
    void endRow();
    /// Skips every row of element e (beginElement included).
    void skipElement(const PlyElement& e);
    /// After the last element: throws if an ascii body has non-blank lines left (wrong counts).
    /// Binary trailing bytes are tolerated (some writers pad).
    void finish();

    /// "element vertex row 12 (line 30)" or "element vertex row 12 (byte offset 4711)".
    std::string location() const;
    /// Throws FormatError(name, location(), message).
    [[noreturn]] void fail(const std::string& message) const;
    const std::string& name() const noexcept { return m_name; }
    PlyFormat format() const noexcept { return m_format; }

private:
    double readBinary(PlyType t);
    std::string_view nextToken();

    std::string_view m_bytes;
    std::string m_name;
    PlyFormat m_format;
    std::size_t m_pos;          ///< binary: next byte; ascii: start of the next line
    std::size_t m_line;         ///< ascii: 1-based number of the next line
    int m_lineEnds = -1;        ///< ascii: TextCursor::lineEnds() of the body (CR-only or not)
    const PlyElement* m_element = nullptr;
    std::uint64_t m_row = 0;
    std::size_t m_rowOffset = 0;
    std::size_t m_rowLine = 0;
    std::vector<std::string_view> m_tokens;  ///< ascii: tokens of the current row
    std::size_t m_tokenIndex = 0;
};

}  // namespace qs
