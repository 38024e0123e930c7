#include "core/common/Json.h"

#include "core/common/Error.h"

#include <cmath>
#include <cstdio>
#include <cctype>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

namespace qs {

const char* Json::typeName(Type t) noexcept {
    switch (t) {
        case Type::Null: return "null";
        case Type::Bool: return "a boolean";
        case Type::Number: return "a number";
        case Type::String: return "a string";
        case Type::Array: return "an array";
        case Type::Object: return "an object";
    }
    return "?";
}

namespace {
[[noreturn]] void typeError(const std::string& path, const char* expected, Json::Type got) {
    throw FormatError("", path.empty() ? std::string("value") : path,
                      std::string("expected ") + expected + ", got " + Json::typeName(got));
}
}  // namespace

bool Json::asBool(const std::string& path) const {
    if (m_type != Type::Bool) typeError(path, "a boolean", m_type);
    return m_bool;
}
double Json::asNumber(const std::string& path) const {
    if (m_type != Type::Number) typeError(path, "a number", m_type);
    return m_num;
}
std::int64_t Json::asInt(const std::string& path) const {
    double d = asNumber(path);
    if (std::floor(d) != d || std::fabs(d) > 9.007199254740992e15)
        throw FormatError("", path.empty() ? std::string("value") : path,
                          "expected an integer, got " + Json(d).dump());
    return std::int64_t(d);
}
const std::string& Json::asString(const std::string& path) const {
    if (m_type != Type::String) typeError(path, "a string", m_type);
    return m_str;
}
const Json::Array& Json::asArray(const std::string& path) const {
    if (m_type != Type::Array) typeError(path, "an array", m_type);
    return m_arr;
}
const Json::Object& Json::asObject(const std::string& path) const {
    if (m_type != Type::Object) typeError(path, "an object", m_type);
    return m_obj;
}
Json::Array& Json::asArray(const std::string& path) {
    if (m_type != Type::Array) typeError(path, "an array", m_type);
    return m_arr;
}
Json::Object& Json::asObject(const std::string& path) {
    if (m_type != Type::Object) typeError(path, "an object", m_type);
    return m_obj;
}

const Json* Json::find(const std::string& key) const noexcept {
    if (m_type != Type::Object) return nullptr;
    for (const auto& kv : m_obj)
        if (kv.first == key) return &kv.second;
    return nullptr;
}

const Json& Json::at(const std::string& key, const std::string& path) const {
    asObject(path);
    if (const Json* v = find(key)) return *v;
    throw FormatError("", path.empty() ? std::string("object") : path, "missing key \"" + key + "\"");
}

Json& Json::set(const std::string& key, Json value) {
    if (m_type == Type::Null) m_type = Type::Object;
    asObject();
    for (auto& kv : m_obj)
        if (kv.first == key) {
            kv.second = std::move(value);
            return kv.second;
        }
    m_obj.emplace_back(key, std::move(value));
    return m_obj.back().second;
}

std::size_t Json::size() const noexcept {
    if (m_type == Type::Array) return m_arr.size();
    if (m_type == Type::Object) return m_obj.size();
    return 0;
}

Json& Json::push(Json value) {
    if (m_type == Type::Null) m_type = Type::Array;
    asArray();
    m_arr.push_back(std::move(value));
    return m_arr.back();
}

bool Json::operator==(const Json& o) const {
    if (m_type != o.m_type) return false;
    switch (m_type) {
        case Type::Null: return true;
        case Type::Bool: return m_bool == o.m_bool;
        case Type::Number: return m_num == o.m_num;
        case Type::String: return m_str == o.m_str;
        case Type::Array: return m_arr == o.m_arr;
        case Type::Object: return m_obj == o.m_obj;
    }
    return false;
}

// ---------------------------------------------------------------- writer
namespace {
void escapeTo(std::string& out, const std::string& s) {
    out += '"';
    for (unsigned char c : s) {
        switch (c) {
            case '"': out += "\\\""; break;
            case '\\': out += "\\\\"; break;
            case '\n': out += "\\n"; break;
            case '\r': out += "\\r"; break;
            case '\t': out += "\\t"; break;
            case '\b': out += "\\b"; break;
            case '\f': out += "\\f"; break;
            default:
                if (c < 0x20) {
                    char buf[8];
                    std::snprintf(buf, sizeof buf, "\\u%04x", c);
                    out += buf;
                } else {
                    out += char(c);
                }
        }
    }
    out += '"';
}

void numberTo(std::string& out, double d) {
    if (!std::isfinite(d)) {
        out += "null";
        return;
    }
    if (std::floor(d) == d && std::fabs(d) < 1e15) {
        char buf[32];
        std::snprintf(buf, sizeof buf, "%.0f", d);
        out += buf;
        return;
    }
    char buf[32];
    // Shortest representation that round-trips.
    for (int prec = 6; prec <= 17; ++prec) {
        std::snprintf(buf, sizeof buf, "%.*g", prec, d);
        if (std::strtod(buf, nullptr) == d) break;
    }
    out += buf;
}
}  // namespace

void Json::dumpTo(std::string& out, int indent, int level) const {
    auto newline = [&](int lvl) {
        if (indent < 0) return;
        out += '\n';
        out.append(std::size_t(indent * lvl), ' ');
    };
    switch (m_type) {
        case Type::Null: out += "null"; break;
        case Type::Bool: out += m_bool ? "true" : "false"; break;
        case Type::Number: numberTo(out, m_num); break;
        case Type::String: escapeTo(out, m_str); break;
        case Type::Array:
            out += '[';
            for (std::size_t i = 0; i < m_arr.size(); ++i) {
                if (i) out += indent < 0 ? "," : ",";
                newline(level + 1);
                m_arr[i].dumpTo(out, indent, level + 1);
            }
            if (!m_arr.empty()) newline(level);
            out += ']';
            break;
        case Type::Object:
            out += '{';
            for (std::size_t i = 0; i < m_obj.size(); ++i) {
                if (i) out += ',';
                newline(level + 1);
                escapeTo(out, m_obj[i].first);
                out += indent < 0 ? ":" : ": ";
                m_obj[i].second.dumpTo(out, indent, level + 1);
            }
            if (!m_obj.empty()) newline(level);
            out += '}';
            break;
    }
}

std::string Json::dump(int indent) const {
    std::string out;
    dumpTo(out, indent, 0);
    return out;
}

// ---------------------------------------------------------------- parser
namespace {
class Parser {
public:
    Parser(const std::string& text, const std::string& source) : m_s(text), m_src(source) {}

    Json parseDocument() {
        skipWs();
        Json v = parseValue(0);
        skipWs();
        if (m_i != m_s.size()) fail("unexpected text after the JSON value");
        return v;
    }

private:
    [[noreturn]] void fail(const std::string& what) const {
        std::size_t line = 1, col = 1;
        for (std::size_t k = 0; k < m_i && k < m_s.size(); ++k) {
            if (m_s[k] == '\n') {
                ++line;
                col = 1;
            } else {
                ++col;
            }
        }
        throw FormatError(m_src, "line " + std::to_string(line) + ", column " + std::to_string(col), what);
    }
    void skipWs() {
        while (m_i < m_s.size() && (m_s[m_i] == ' ' || m_s[m_i] == '\t' || m_s[m_i] == '\n' || m_s[m_i] == '\r'))
            ++m_i;
    }
    bool consume(const char* word) {
        std::size_t n = std::strlen(word);
        if (m_s.compare(m_i, n, word) == 0) {
            m_i += n;
            return true;
        }
        return false;
    }
    Json parseValue(int depth) {
        if (depth > 512) fail("nesting deeper than 512 levels");
        if (m_i >= m_s.size()) fail("unexpected end of input, expected a value");
        char c = m_s[m_i];
        if (c == '{') return parseObject(depth);
        if (c == '[') return parseArray(depth);
        if (c == '"') return Json(parseString());
        if (c == '-' || (c >= '0' && c <= '9')) return parseNumber();
        if (consume("true")) return Json(true);
        if (consume("false")) return Json(false);
        if (consume("null")) return Json();
        fail(std::string("unexpected character '") + c + "', expected a value");
    }
    Json parseObject(int depth) {
        ++m_i;
        Json obj = Json::object();
        skipWs();
        if (m_i < m_s.size() && m_s[m_i] == '}') {
            ++m_i;
            return obj;
        }
        for (;;) {
            skipWs();
            if (m_i >= m_s.size() || m_s[m_i] != '"') fail("expected a string key in object");
            std::string key = parseString();
            if (obj.contains(key)) fail("duplicate key \"" + key + "\"");
            skipWs();
            if (m_i >= m_s.size() || m_s[m_i] != ':') fail("expected ':' after key \"" + key + "\"");
            ++m_i;
            skipWs();
            obj.asObject().emplace_back(key, parseValue(depth + 1));
            skipWs();
            if (m_i < m_s.size() && m_s[m_i] == ',') {
                ++m_i;
                continue;
            }
            if (m_i < m_s.size() && m_s[m_i] == '}') {
                ++m_i;
                return obj;
            }
            fail("expected ',' or '}' in object");
        }
    }
    Json parseArray(int depth) {
        ++m_i;
        Json arr = Json::array();
        skipWs();
        if (m_i < m_s.size() && m_s[m_i] == ']') {
            ++m_i;
            return arr;
        }
        for (;;) {
            skipWs();
            arr.asArray().push_back(parseValue(depth + 1));
            skipWs();
            if (m_i < m_s.size() && m_s[m_i] == ',') {
                ++m_i;
                continue;
            }
            if (m_i < m_s.size() && m_s[m_i] == ']') {
                ++m_i;
                return arr;
            }
            fail("expected ',' or ']' in array");
        }
    }
    static void utf8(std::string& out, unsigned cp) {
        if (cp < 0x80) {
            out += char(cp);
        } else if (cp < 0x800) {
            out += char(0xC0 | (cp >> 6));
            out += char(0x80 | (cp & 0x3F));
        } else if (cp < 0x10000) {
            out += char(0xE0 | (cp >> 12));
            out += char(0x80 | ((cp >> 6) & 0x3F));
            out += char(0x80 | (cp & 0x3F));
        } else {
            out += char(0xF0 | (cp >> 18));
            out += char(0x80 | ((cp >> 12) & 0x3F));
            out += char(0x80 | ((cp >> 6) & 0x3F));
            out += char(0x80 | (cp & 0x3F));
        }
    }
    unsigned hex4() {
        if (m_i + 4 > m_s.size()) fail("truncated \\u escape");
        unsigned v = 0;
        for (int k = 0; k < 4; ++k) {
            char h = m_s[m_i++];
            v <<= 4;
            if (h >= '0' && h <= '9') v |= unsigned(h - '0');
            else if (h >= 'a' && h <= 'f') v |= unsigned(h - 'a' + 10);
            else if (h >= 'A' && h <= 'F') v |= unsigned(h - 'A' + 10);
            else fail("bad hex digit in \\u escape");
        }
        return v;
    }
    std::string parseString() {
        ++m_i;  // opening quote
        std::string out;
        for (;;) {
            if (m_i >= m_s.size()) fail("unterminated string");
            char c = m_s[m_i++];
            if (c == '"') return out;
            if (static_cast<unsigned char>(c) < 0x20) fail("control character in string");
            if (c != '\\') {
                out += c;
                continue;
            }
            if (m_i >= m_s.size()) fail("unterminated escape");
            char e = m_s[m_i++];
            switch (e) {
                case '"': out += '"'; break;
                case '\\': out += '\\'; break;
                case '/': out += '/'; break;
                case 'b': out += '\b'; break;
                case 'f': out += '\f'; break;
                case 'n': out += '\n'; break;
                case 'r': out += '\r'; break;
                case 't': out += '\t'; break;
                case 'u': {
                    unsigned cp = hex4();
                    if (cp >= 0xD800 && cp < 0xDC00) {
                        if (!consume("\\u")) fail("unpaired surrogate in \\u escape");
                        unsigned lo = hex4();
                        if (lo < 0xDC00 || lo >= 0xE000) fail("bad low surrogate in \\u escape");
                        cp = 0x10000 + ((cp - 0xD800) << 10) + (lo - 0xDC00);
                    }
                    utf8(out, cp);
                    break;
                }
                default: fail(std::string("unknown escape '\\") + e + "'");
            }
        }
    }
    Json parseNumber() {
        std::size_t start = m_i;
        if (m_s[m_i] == '-') ++m_i;
        if (m_i >= m_s.size()) fail("truncated number");
        if (m_s[m_i] == '0') {
            ++m_i;
        } else if (m_s[m_i] >= '1' && m_s[m_i] <= '9') {
            while (m_i < m_s.size() && std::isdigit(static_cast<unsigned char>(m_s[m_i]))) ++m_i;
        } else {
            fail("bad number");
        }
        if (m_i < m_s.size() && m_s[m_i] == '.') {
            ++m_i;
            if (m_i >= m_s.size() || !std::isdigit(static_cast<unsigned char>(m_s[m_i]))) fail("digit expected after '.'");
            while (m_i < m_s.size() && std::isdigit(static_cast<unsigned char>(m_s[m_i]))) ++m_i;
        }
        if (m_i < m_s.size() && (m_s[m_i] == 'e' || m_s[m_i] == 'E')) {
            ++m_i;
            if (m_i < m_s.size() && (m_s[m_i] == '+' || m_s[m_i] == '-')) ++m_i;
            if (m_i >= m_s.size() || !std::isdigit(static_cast<unsigned char>(m_s[m_i]))) fail("digit expected in exponent");
            while (m_i < m_s.size() && std::isdigit(static_cast<unsigned char>(m_s[m_i]))) ++m_i;
        }
        std::string text = m_s.substr(start, m_i - start);
        double d = std::strtod(text.c_str(), nullptr);
        if (!std::isfinite(d)) fail("number out of range: " + text);
        return Json(d);
    }

    const std::string& m_s;
    std::string m_src;
    std::size_t m_i = 0;
};
}  // namespace

Json Json::parse(const std::string& text, const std::string& source) {
    return Parser(text, source).parseDocument();
}

Json Json::parseFile(const std::string& path) {
    std::error_code ec;
    if (std::filesystem::is_directory(path, ec)) throw FormatError(path, "", "is a directory: expected a JSON file");
    std::ifstream f(path, std::ios::binary);
    if (!f) throw FormatError(path, "", "cannot open file for reading");
    std::stringstream ss;
    ss << f.rdbuf();
    return parse(ss.str(), path);
}

}  // namespace qs
