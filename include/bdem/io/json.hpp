#pragma once
// Flat JSON objects for run summaries ({"key": number | string | bool, ...}):
// an ordered builder/writer and a small reader for the same subset.

#include "bdem/core/error.hpp"
#include "bdem/io/atomic_file.hpp"

#include <charconv>
#include <cmath>
#include <concepts>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <sstream>
#include <string>
#include <string_view>
#include <system_error>
#include <utility>
#include <variant>
#include <vector>

namespace bdem::io {

namespace detail {

inline std::string json_quote(std::string_view s) {
    static constexpr char hex[] = "0123456789abcdef";
    std::string r = "\"";
    for (char ch : s) {
        const auto c = static_cast<unsigned char>(ch);
        switch (c) {
            case '"': r += "\\\""; break;
            case '\\': r += "\\\\"; break;
            case '\b': r += "\\b"; break;
            case '\f': r += "\\f"; break;
            case '\n': r += "\\n"; break;
            case '\r': r += "\\r"; break;
            case '\t': r += "\\t"; break;
            default:
                if (c < 0x20) {
                    r += "\\u00";
                    r += hex[c >> 4];
                    r += hex[c & 0xF];
                } else {
                    r += ch;  // UTF-8 passes through unchanged
                }
        }
    }
    return r + '"';
}

}  // namespace detail

/// Ordered flat JSON object. Keys keep their first insertion position; setting a key
/// again replaces its value in place. Doubles are written with 17 significant digits
/// and always contain '.' or an exponent, so a reader can tell them from integers.
class JsonSummary {
public:
    void set(std::string key, double value) {
        if (!std::isfinite(value))
            throw Error("JSON summary: value of '" + key + "' is " + std::to_string(value) +
                        ", which JSON cannot represent");
        char buf[40];
        auto r = std::to_chars(buf, buf + sizeof buf, value, std::chars_format::general, 17);
        std::string text(buf, r.ptr);
        if (text.find_first_of(".eE") == std::string::npos) text += ".0";
        put(std::move(key), std::move(text));
    }
    void set(std::string key, float value) { set(std::move(key), static_cast<double>(value)); }
    template <std::integral T>
        requires(!std::same_as<T, bool> && !std::same_as<T, char>)
    void set(std::string key, T value) {
        put(std::move(key), std::to_string(value));
    }
    void set(std::string key, bool value) { put(std::move(key), value ? "true" : "false"); }
    void set(std::string key, std::string_view value) {
        put(std::move(key), detail::json_quote(value));
    }
    void set(std::string key, const std::string& value) {
        set(std::move(key), std::string_view(value));
    }
    void set(std::string key, const char* value) { set(std::move(key), std::string_view(value)); }

    bool contains(std::string_view key) const { return find(key) != entries_.end(); }
    std::size_t size() const { return entries_.size(); }

    /// The object, one key per line, ending with a newline.
    std::string str() const {
        if (entries_.empty()) return "{}\n";
        std::string s = "{\n";
        for (std::size_t i = 0; i < entries_.size(); ++i) {
            s += "  " + detail::json_quote(entries_[i].first) + ": " + entries_[i].second;
            s += i + 1 < entries_.size() ? ",\n" : "\n";
        }
        return s + "}\n";
    }

    /// Writes str() to `path` atomically.
    void write(const std::filesystem::path& path) const {
        write_file_atomically(path, [&](std::ostream& os) { os << str(); });
    }

private:
    using Entries = std::vector<std::pair<std::string, std::string>>;  // key, JSON text

    Entries::const_iterator find(std::string_view key) const {
        for (auto it = entries_.begin(); it != entries_.end(); ++it)
            if (it->first == key) return it;
        return entries_.end();
    }
    void put(std::string key, std::string json) {
        for (auto& e : entries_)
            if (e.first == key) {
                e.second = std::move(json);
                return;
            }
        entries_.emplace_back(std::move(key), std::move(json));
    }

    Entries entries_;
};

/// A value read back from a flat JSON object. Numbers without '.', 'e' or 'E' that fit
/// in int64 are integers; all other numbers are doubles.
using JsonValue = std::variant<bool, std::int64_t, double, std::string>;

/// Numeric value of an integer or double entry; throws Error for strings and bools.
inline double json_number(const JsonValue& v) {
    if (const auto* i = std::get_if<std::int64_t>(&v)) return static_cast<double>(*i);
    if (const auto* d = std::get_if<double>(&v)) return *d;
    throw Error("JSON value is not a number");
}

/// Parses a flat JSON object of numbers, strings and booleans (no nesting, no null).
inline std::map<std::string, JsonValue> parse_flat_json(std::string_view text) {
    std::size_t pos = 0;
    const auto fail = [&](const std::string& what) -> void {
        throw Error("JSON parse error at offset " + std::to_string(pos) + ": " + what);
    };
    const auto skip_ws = [&] {
        while (pos < text.size() && (text[pos] == ' ' || text[pos] == '\t' ||
                                     text[pos] == '\n' || text[pos] == '\r'))
            ++pos;
    };
    const auto expect = [&](char c) {
        skip_ws();
        if (pos >= text.size() || text[pos] != c) fail(std::string("expected '") + c + "'");
        ++pos;
    };
    const auto hex4 = [&]() -> unsigned {
        if (pos + 4 > text.size()) fail("truncated \\u escape");
        unsigned v = 0;
        auto r = std::from_chars(text.data() + pos, text.data() + pos + 4, v, 16);
        if (r.ec != std::errc() || r.ptr != text.data() + pos + 4) fail("bad \\u escape");
        pos += 4;
        return v;
    };
    const auto append_utf8 = [](std::string& s, unsigned cp) {
        if (cp < 0x80) {
            s += static_cast<char>(cp);
        } else if (cp < 0x800) {
            s += static_cast<char>(0xC0 | (cp >> 6));
            s += static_cast<char>(0x80 | (cp & 0x3F));
        } else if (cp < 0x10000) {
            s += static_cast<char>(0xE0 | (cp >> 12));
            s += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
            s += static_cast<char>(0x80 | (cp & 0x3F));
        } else {
            s += static_cast<char>(0xF0 | (cp >> 18));
            s += static_cast<char>(0x80 | ((cp >> 12) & 0x3F));
            s += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
            s += static_cast<char>(0x80 | (cp & 0x3F));
        }
    };
    const auto parse_string = [&]() -> std::string {
        expect('"');
        std::string s;
        while (true) {
            if (pos >= text.size()) fail("unterminated string");
            const char c = text[pos++];
            if (c == '"') return s;
            if (c != '\\') {
                s += c;
                continue;
            }
            if (pos >= text.size()) fail("unterminated escape");
            switch (const char e = text[pos++]) {
                case '"': case '\\': case '/': s += e; break;
                case 'b': s += '\b'; break;
                case 'f': s += '\f'; break;
                case 'n': s += '\n'; break;
                case 'r': s += '\r'; break;
                case 't': s += '\t'; break;
                case 'u': {
                    unsigned cp = hex4();
                    if (cp >= 0xD800 && cp < 0xDC00 && text.substr(pos, 2) == "\\u") {
                        pos += 2;
                        const unsigned lo = hex4();
                        cp = 0x10000 + ((cp - 0xD800) << 10) + (lo - 0xDC00);
                    }
                    append_utf8(s, cp);
                    break;
                }
                default: fail(std::string("bad escape '\\") + e + "'");
            }
        }
    };
    const auto parse_value = [&]() -> JsonValue {
        skip_ws();
        if (pos >= text.size()) fail("missing value");
        if (text[pos] == '"') return parse_string();
        if (text.substr(pos, 4) == "true") { pos += 4; return true; }
        if (text.substr(pos, 5) == "false") { pos += 5; return false; }
        const std::size_t start = pos;
        while (pos < text.size() && std::string_view("+-0123456789.eE").find(text[pos]) !=
                                        std::string_view::npos)
            ++pos;
        const std::string_view num = text.substr(start, pos - start);
        if (num.empty()) fail("unsupported value (only numbers, strings and booleans)");
        if (num.find_first_of(".eE") == std::string_view::npos) {
            std::int64_t i = 0;
            auto r = std::from_chars(num.data(), num.data() + num.size(), i);
            if (r.ec == std::errc() && r.ptr == num.data() + num.size()) return i;
        }
        double d = 0;
        auto r = std::from_chars(num.data(), num.data() + num.size(), d);
        if (r.ec != std::errc() || r.ptr != num.data() + num.size())
            fail("bad number '" + std::string(num) + "'");
        return d;
    };

    std::map<std::string, JsonValue> result;
    expect('{');
    skip_ws();
    if (pos < text.size() && text[pos] == '}') {
        ++pos;
    } else {
        while (true) {
            std::string key = parse_string();
            expect(':');
            result[std::move(key)] = parse_value();
            skip_ws();
            if (pos < text.size() && text[pos] == ',') { ++pos; continue; }
            expect('}');
            break;
        }
    }
    skip_ws();
    if (pos != text.size()) fail("trailing characters after the object");
    return result;
}

/// Reads a file written by JsonSummary::write (or any flat JSON object).
inline std::map<std::string, JsonValue> read_flat_json(const std::filesystem::path& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw Error("cannot read JSON file '" + path.string() + "'");
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    try {
        return parse_flat_json(text);
    } catch (const Error& e) {
        throw Error("'" + path.string() + "': " + e.what());
    }
}

}  // namespace bdem::io
