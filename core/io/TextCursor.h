#pragma once
/// \file TextCursor.h
/// Line and token scanning over a byte buffer for the text parts of PLY and PCD files
/// (headers, ascii bodies). Locale independent (std::from_chars); accepts LF, CRLF and CR lines.

#include <cstddef>
#include <cstdint>
#include <string_view>

namespace qs {

/// Reads lines from text[offset...]; tracks the 1-based line number for error messages.
class TextCursor {
public:
    /// text: the whole file; offset: where to start; firstLine: number of the line at offset;
    /// crMode: lineEnds() of an earlier cursor on the same text (-1: decide on the first line).
    explicit TextCursor(std::string_view text, std::size_t offset = 0, std::size_t firstLine = 1, int crMode = -1) noexcept
        : m_text(text), m_pos(offset), m_nextLine(firstLine), m_crMode(crMode) {}

    /// 1 when lone CRs end lines, 0 for LF / CRLF, -1 before the first nextLine(); hand it to
    /// the next cursor on the same text to skip the decision.
    int lineEnds() const noexcept { return m_crMode; }

    bool atEnd() const noexcept { return m_pos >= m_text.size(); }
    /// Byte offset of the next unread byte.
    std::size_t offset() const noexcept { return m_pos; }
    /// 1-based number of the line returned by the last nextLine() (0 before the first).
    std::size_t lineNumber() const noexcept { return m_nextLine - 1; }
    /// Byte offset where the line returned by the last nextLine() starts.
    std::size_t lineOffset() const noexcept { return m_lineStart; }

    /// The next line without its terminator ("\n", "\r\n", or a lone "\r" as in classic Mac OS
    /// files: other tools write them, and a CR-only file read as one line silently misread its
    /// columns); false at the end of the text. Whether lone CRs end lines is decided on the first
    /// line (a CR before its end), so LF and CRLF text costs one search per line as before.
    bool nextLine(std::string_view& line) noexcept {
        if (m_pos >= m_text.size()) return false;
        if (m_crMode != 0) {
            if (m_crMode < 0) decideLineEnds();
            if (m_crMode > 0) return nextCrLine(line);
        }
        m_lineStart = m_pos;
        const std::size_t nl = m_text.find('\n', m_pos);
        const std::size_t end = nl == std::string_view::npos ? m_text.size() : nl;
        line = m_text.substr(m_pos, end - m_pos);
        if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
        m_pos = nl == std::string_view::npos ? m_text.size() : nl + 1;
        ++m_nextLine;
        return true;
    }

private:
    /// Lone CRs end lines when the first line has a CR before its end.
    void decideLineEnds() noexcept {
        const std::size_t nl = m_text.find('\n', m_pos);
        const std::string_view first = m_text.substr(m_pos, nl == std::string_view::npos ? nl : nl - m_pos);
        const std::size_t cr = first.find('\r');
        m_crMode = cr != std::string_view::npos && cr + 1 < first.size() ? 1 : 0;
    }
    bool nextCrLine(std::string_view& line) noexcept {
        m_lineStart = m_pos;
        const std::size_t cr = m_text.find('\r', m_pos);
        const std::size_t end = cr == std::string_view::npos ? m_text.size() : cr;
        line = m_text.substr(m_pos, end - m_pos);
        m_pos = cr == std::string_view::npos ? m_text.size() : cr + 1;
        ++m_nextLine;
        return true;
    }

    std::string_view m_text;
    std::size_t m_pos = 0;
    std::size_t m_nextLine = 1;
    std::size_t m_lineStart = 0;
    int m_crMode = -1;  ///< -1 undecided, 1: lone CRs end lines, 0: LF / CRLF
};

/// text without a leading UTF-8 byte order mark (EF BB BF), which some Windows tools write
/// before text files (CSV exports, OBJ, ascii STL).
inline std::string_view skipUtf8Bom(std::string_view text) noexcept {
    return text.substr(0, 3) == "\xEF\xBB\xBF" ? text.substr(3) : text;
}

/// Splits a line into whitespace-separated tokens (space, tab, \r, \f, \v).
class TokenSplitter {
public:
    explicit TokenSplitter(std::string_view line) noexcept : m_line(line) {}
    bool next(std::string_view& token) noexcept {
        while (m_pos < m_line.size() && isSpace(m_line[m_pos])) ++m_pos;
        if (m_pos >= m_line.size()) return false;
        const std::size_t start = m_pos;
        while (m_pos < m_line.size() && !isSpace(m_line[m_pos])) ++m_pos;
        token = m_line.substr(start, m_pos - start);
        return true;
    }
    /// The rest of the line after the current position, leading blanks removed.
    std::string_view rest() noexcept {
        while (m_pos < m_line.size() && isSpace(m_line[m_pos])) ++m_pos;
        return m_line.substr(m_pos);
    }
    static bool isSpace(char c) noexcept {
        return c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v';
    }

private:
    std::string_view m_line;
    std::size_t m_pos = 0;
};

/// Parses a whole token as a decimal floating-point number ("nan", "inf" accepted, an optional
/// leading '+'). False if the token is not entirely a number.
bool parseDouble(std::string_view token, double& value) noexcept;
/// Parses a whole token as a decimal integer (optional sign). False on junk or overflow.
bool parseInt64(std::string_view token, std::int64_t& value) noexcept;
bool parseUInt64(std::string_view token, std::uint64_t& value) noexcept;

/// token quoted and shortened to at most 40 characters, for error messages.
std::string_view shortToken(std::string_view token) noexcept;

}  // namespace qs
