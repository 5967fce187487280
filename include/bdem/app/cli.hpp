#pragma once
// Command-line parsing for the bdem scene programs.
//
//   bdem::app::Cli cli("box_fill", "Fills a box with ballast grains.");
//   bdem::app::CommonOptions common;
//   bdem::app::add_common_options(cli, common);
//   double radius = 0.025;
//   cli.option("--radius", radius, "m", "mean grain radius", std::pair{0.001, 0.1});
//   if (cli.parse(argc, argv) == bdem::app::Cli::Result::help_shown) return 0;
//
// Options are bound to variables; a variable's value at registration is the default
// shown by --help. Both "--flag value" and "--flag=value" are accepted.

#include "bdem/core/error.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <concepts>
#include <cstddef>
#include <exception>
#include <functional>
#include <iostream>
#include <limits>
#include <optional>
#include <ostream>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <system_error>
#include <type_traits>
#include <utility>
#include <vector>

namespace bdem::app {

/// A bad command line: unknown flag, malformed or out-of-range value, stray argument.
class CliError : public Error {
public:
    using Error::Error;
};

namespace detail {

inline std::string shortest(double v) {
    char buf[40];
    auto r = std::to_chars(buf, buf + sizeof buf, v);
    return std::string(buf, r.ptr);
}

template <class T>
std::string number_text(T v) {
    if constexpr (std::is_floating_point_v<T>)
        return shortest(static_cast<double>(v));
    else
        return std::to_string(v);
}

inline std::string with_unit(std::string text, std::string_view unit) {
    if (!unit.empty()) (text += ' ') += unit;
    return text;
}

/// "in [lo, hi] unit", or ">= lo unit" / "<= hi unit" when one side is unbounded.
template <class T>
std::string range_text(T lo, T hi, std::string_view unit) {
    const bool no_lo = std::is_floating_point_v<T> ? std::isinf(static_cast<double>(lo))
                                                   : lo == std::numeric_limits<T>::lowest();
    const bool no_hi = std::is_floating_point_v<T> ? std::isinf(static_cast<double>(hi))
                                                   : hi == std::numeric_limits<T>::max();
    if (no_lo && no_hi) return "any value";
    if (no_hi) return with_unit(">= " + number_text(lo), unit);
    if (no_lo) return with_unit("<= " + number_text(hi), unit);
    return with_unit("in [" + number_text(lo) + ", " + number_text(hi) + "]", unit);
}

inline std::size_t edit_distance(std::string_view a, std::string_view b) {
    std::vector<std::size_t> row(b.size() + 1);
    for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
    for (std::size_t i = 1; i <= a.size(); ++i) {
        std::size_t diag = row[0];
        row[0] = i;
        for (std::size_t j = 1; j <= b.size(); ++j) {
            const std::size_t up = row[j];
            row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] != b[j - 1])});
            diag = up;
        }
    }
    return row[b.size()];
}

/// Parses the whole of `s` as a finite double ("1e-3" ok; "", "12abc", "nan", "inf" not).
inline std::optional<double> parse_double(std::string_view s) {
    if (!s.empty() && s.front() == '+') s.remove_prefix(1);
    if (s.empty() || s.front() == '+') return std::nullopt;
    double v = 0;
    const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
    if (r.ec != std::errc() || r.ptr != s.data() + s.size() || !std::isfinite(v))
        return std::nullopt;
    return v;
}

inline std::string_view strip_dashes(std::string_view flag) {
    while (!flag.empty() && flag.front() == '-') flag.remove_prefix(1);
    return flag;
}

}  // namespace detail

class Cli {
public:
    enum class Result { run, help_shown };

    Cli(std::string program, std::string description)
        : program_(std::move(program)), description_(std::move(description)) {}

    /// Floating-point option; `range` is inclusive (use ±infinity for an open side).
    void option(std::string flag, double& v, std::string unit, std::string help,
                std::optional<std::pair<double, double>> range = {}) {
        Opt o = make(flag, unit.empty() ? "<number>" : "<" + unit + ">", std::move(help));
        o.default_text = detail::with_unit(detail::shortest(v), unit);
        if (range) o.constraint = detail::range_text(range->first, range->second, unit);
        o.apply = [&v, range, unit, name = o.name](std::string_view s, bool) {
            const auto x = detail::parse_double(s);
            if (!x) bad(name, s, "expected a finite number" + (unit.empty() ? "" : " in " + unit));
            if (range && !(*x >= range->first && *x <= range->second))
                bad(name, s, "must be " + detail::range_text(range->first, range->second, unit));
            v = *x;
        };
        o.current = [&v] { return detail::shortest(v); };
        add(std::move(o));
    }

    /// Integer option (int, long, long long, unsigned, std::size_t, ...); `range` is
    /// inclusive. Integral values in exponent form such as "2e5" are accepted.
    template <std::integral T>
        requires(!std::same_as<T, bool>)
    void option(std::string flag, T& v, std::string unit, std::string help,
                std::optional<std::pair<std::type_identity_t<T>, std::type_identity_t<T>>> range = {}) {
        Opt o = make(flag, unit.empty() ? "<integer>" : "<" + unit + ">", std::move(help));
        o.default_text = detail::with_unit(std::to_string(v), unit);
        if (range) o.constraint = detail::range_text(range->first, range->second, unit);
        o.apply = [&v, range, unit, name = o.name](std::string_view s, bool) {
            // a value outside the type (e.g. -5 for an unsigned option) names the option's range when it has one
            const std::string why = range ? "must be " + detail::range_text(range->first, range->second, unit) : std::string();
            v = parse_integer<T>(name, s, why);
            if (range && (v < range->first || v > range->second)) bad(name, s, why);
        };
        o.current = [&v] { return std::to_string(v); };
        add(std::move(o));
    }

    /// Text option; `unit` only names the value in --help (e.g. "dir", "file").
    void option(std::string flag, std::string& v, std::string unit, std::string help) {
        Opt o = make(flag, unit.empty() ? "<text>" : "<" + unit + ">", std::move(help));
        o.default_text = v.empty() ? "\"\"" : v;
        o.apply = [&v](std::string_view s, bool) { v = std::string(s); };
        o.current = [&v] { return v; };
        add(std::move(o));
    }

    /// Switch: "--flag" sets true; "--flag=true|false" (also 1/0, yes/no, on/off).
    void option(std::string flag, bool& v, std::string help) {
        Opt o = make(flag, "", std::move(help));
        o.is_switch = true;
        o.default_text = v ? "true" : "false";
        o.apply = [&v, name = o.name](std::string_view s, bool has_value) {
            if (!has_value || s == "true" || s == "1" || s == "yes" || s == "on")
                v = true;
            else if (s == "false" || s == "0" || s == "no" || s == "off")
                v = false;
            else
                bad(name, s, "expected true or false");
        };
        o.current = [&v] { return std::string(v ? "true" : "false"); };
        add(std::move(o));
    }

    /// Text option restricted to `choices`; the current value must be one of them.
    void choice(std::string flag, std::string& v, std::vector<std::string> choices,
                std::string help) {
        if (std::find(choices.begin(), choices.end(), v) == choices.end())
            throw std::logic_error("Cli::choice: default '" + v + "' of " + flag +
                                   " is not among its choices");
        std::string list;
        for (const auto& c : choices) list += (list.empty() ? "" : ", ") + c;
        Opt o = make(flag, "<choice>", std::move(help));
        o.default_text = v;
        o.constraint = "one of: " + list;
        o.apply = [&v, choices, list, name = o.name](std::string_view s, bool) {
            if (std::find(choices.begin(), choices.end(), s) == choices.end())
                bad(name, s, "must be one of: " + list);
            v = std::string(s);
        };
        o.current = [&v] { return v; };
        add(std::move(o));
    }

    /// Parses argv[1..argc). Prints the help and returns help_shown if --help or -h is
    /// present (the caller should then exit with status 0). Throws CliError otherwise
    /// on any problem; variables of options given before the problem may be updated.
    Result parse(int argc, const char* const* argv, std::ostream& help_out = std::cout) {
        for (int i = 1; i < argc; ++i) {
            const std::string_view a = argv[i];
            if (a == "--help" || a == "-h") {
                help_out << help();
                return Result::help_shown;
            }
        }
        std::string last_switch;
        for (int i = 1; i < argc; ++i) {
            const std::string_view arg = argv[i];
            if (arg.size() < 3 || arg.substr(0, 2) != "--") {
                if (arg.size() > 1 && arg[0] == '-' && arg != "--" && !detail::parse_double(arg))
                    throw CliError(unknown_message(arg));
                std::string msg = "unexpected argument '" + std::string(arg) +
                                  "' (all arguments are --options)";
                if (!last_switch.empty())
                    msg += "; --" + last_switch + " is a switch, use --" + last_switch + "=" +
                           std::string(arg);
                throw CliError(msg);
            }
            const std::string_view body = arg.substr(2);
            const auto eq = body.find('=');
            const std::string_view name = body.substr(0, eq);
            const bool has_value = eq != std::string_view::npos;
            std::string_view value = has_value ? body.substr(eq + 1) : std::string_view{};

            Opt* o = find(name);
            if (!o) throw CliError(unknown_message(arg.substr(0, has_value ? eq + 2 : arg.size())));
            last_switch.clear();
            if (o->is_switch) {
                if (!has_value) last_switch = o->name;
            } else if (!has_value) {
                if (i + 1 >= argc || std::string_view(argv[i + 1]).substr(0, 2) == "--")
                    throw CliError("missing value for --" + o->name + " (expected " +
                                   o->placeholder + ")");
                value = argv[++i];
            }
            o->apply(value, has_value);
            given_.insert(o->name);
        }
        return Result::run;
    }

    /// True if the flag (with or without leading "--") was given on the command line.
    bool was_set(std::string_view flag) const {
        return given_.count(std::string(detail::strip_dashes(flag))) > 0;
    }

    /// The --help text: usage, description and one line per flag with default and unit.
    std::string help() const {
        std::vector<std::pair<std::string, std::string>> rows;
        rows.emplace_back("--help, -h", "show this help and exit");
        for (const auto& o : opts_) {
            std::string left = "--" + o.name + (o.placeholder.empty() ? "" : " " + o.placeholder);
            std::string right = o.help + " (";
            if (o.is_switch) right += "switch; ";
            right += "default: " + o.default_text;
            if (!o.constraint.empty()) right += "; " + o.constraint;
            rows.emplace_back(std::move(left), right + ")");
        }
        std::size_t width = 0;
        for (const auto& r : rows) width = std::max(width, r.first.size());
        width = std::min<std::size_t>(width, 30);

        std::ostringstream os;
        os << "usage: " << program_ << " [options]\n";
        if (!description_.empty()) os << '\n' << description_ << '\n';
        os << "\noptions:\n";
        for (const auto& [left, right] : rows) {
            os << "  " << left;
            if (left.size() > width)
                os << "\n  " << std::string(width, ' ');
            else
                os << std::string(width - left.size(), ' ');
            os << "  " << right << '\n';
        }
        return os.str();
    }

    /// Current value of every option as ("--flag", text), in registration order;
    /// handy for recording the configuration of a run.
    std::vector<std::pair<std::string, std::string>> values() const {
        std::vector<std::pair<std::string, std::string>> r;
        for (const auto& o : opts_) r.emplace_back("--" + o.name, o.current());
        return r;
    }

    /// "--flag=value" for every option that was not given on the command line (its default),
    /// except --restart: saved with a command line, they let a later build with other defaults
    /// rebuild the same configuration (apply_values).
    std::vector<std::string> unset_values() const {
        std::vector<std::string> r;
        for (const auto& o : opts_)
            if (o.name != "restart" && !given_.count(o.name)) r.push_back("--" + o.name + "=" + o.current());
        return r;
    }

    /// Sets options from "--flag=value" entries (as unset_values writes them) without counting
    /// them as given: was_set() stays false for them. Throws CliError naming an unknown flag or a
    /// value out of range.
    void apply_values(const std::vector<std::string>& entries) {
        for (const std::string& e : entries) {
            const std::string_view body = std::string_view(e).substr(e.rfind("--", 0) == 0 ? 2 : 0);
            const auto eq = body.find('=');
            if (eq == std::string_view::npos) throw CliError("saved option '" + e + "' has no value");
            Opt* o = find(body.substr(0, eq));
            if (!o) throw CliError("saved option '" + e + "' is not an option of " + program_ + " (any more)");
            o->apply(body.substr(eq + 1), true);
        }
    }

    const std::string& program() const { return program_; }

private:
    struct Opt {
        std::string name;         // without leading dashes
        std::string placeholder;  // "<m>", "<integer>", ...; empty for switches
        std::string help;
        std::string default_text;
        std::string constraint;   // "in [a, b] m", "one of: ...", or empty
        bool is_switch = false;
        std::function<void(std::string_view value, bool has_value)> apply;
        std::function<std::string()> current;
    };

    [[noreturn]] static void bad(const std::string& name, std::string_view value,
                                 const std::string& why) {
        throw CliError("invalid value '" + std::string(value) + "' for --" + name + ": " + why);
    }

    /// `range_why`: the message for a value outside the type's range ("" = name the type's range).
    template <class T>
    static T parse_integer(const std::string& name, std::string_view s, const std::string& range_why = {}) {
        using L = std::numeric_limits<T>;
        const std::string type_range = !range_why.empty() ? range_why
                                                          : "must be an integer in [" + std::to_string(L::lowest()) + ", " +
                                                                std::to_string(L::max()) + "]";
        std::string_view digits = s;
        if (!digits.empty() && digits.front() == '+') digits.remove_prefix(1);
        T v{};
        if (!digits.empty() && digits.front() != '+') {
            const auto r = std::from_chars(digits.data(), digits.data() + digits.size(), v);
            if (r.ptr == digits.data() + digits.size()) {
                if (r.ec == std::errc()) return v;
                if (r.ec == std::errc::result_out_of_range) bad(name, s, type_range);
            }
        }
        // Exponent forms ("2e5"), "3.0", negative input for unsigned types, garbage.
        const auto x = detail::parse_double(s);
        if (!x || *x != std::floor(*x)) bad(name, s, "expected an integer");
        if (std::abs(*x) > 9007199254740992.0)  // 2^53: beyond exact double integers
            bad(name, s, type_range);
        if (*x < static_cast<double>(L::lowest()) || *x > static_cast<double>(L::max()))
            bad(name, s, type_range);
        return static_cast<T>(*x);
    }

    Opt make(const std::string& flag, std::string placeholder, std::string help) const {
        const std::string name(detail::strip_dashes(flag));
        const bool valid =
            !name.empty() && std::all_of(name.begin(), name.end(), [](char c) {
                return std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' ||
                       c == '.';
            });
        if (!valid || name == "help" || name == "h")
            throw std::logic_error("Cli: invalid flag name '" + flag + "'");
        for (const auto& o : opts_)
            if (o.name == name) throw std::logic_error("Cli: flag --" + name + " registered twice");
        Opt o;
        o.name = name;
        o.placeholder = std::move(placeholder);
        o.help = std::move(help);
        return o;
    }
    void add(Opt o) { opts_.push_back(std::move(o)); }

    Opt* find(std::string_view name) {
        for (auto& o : opts_)
            if (o.name == name) return &o;
        return nullptr;
    }

    std::string unknown_message(std::string_view arg) const {
        const std::string_view query = detail::strip_dashes(arg);
        std::string best;
        std::size_t best_d = std::numeric_limits<std::size_t>::max();
        const auto consider = [&](const std::string& name) {
            std::size_t d = detail::edit_distance(query, name);
            if (!query.empty() && name.starts_with(query)) d = std::min<std::size_t>(d, 1);
            if (d < best_d) best_d = d, best = name;
        };
        consider("help");
        for (const auto& o : opts_) consider(o.name);
        std::string msg = "unknown option '" + std::string(arg) + "'";
        if (!best.empty() && best_d <= std::max<std::size_t>(2, query.size() / 3))
            msg += "; did you mean '--" + best + "'?";
        else
            msg += " (see --help for the list of options)";
        return msg;
    }

    std::string program_;
    std::string description_;
    std::vector<Opt> opts_;
    std::set<std::string> given_;
};

/// Flags shared by every scene program.
struct CommonOptions {
    std::string out = "out";          ///< output folder
    unsigned long long seed = 1;      ///< random seed
    int threads = 0;                  ///< worker threads, 0 = all cores
    long long vtk_every = 0;          ///< steps between VTK snapshots, 0 = off
    bool quiet = false;               ///< less console output
};

/// Registers --out DIR, --seed N, --threads N, --vtk-every N and --quiet.
inline void add_common_options(Cli& cli, CommonOptions& c) {
    cli.option("--out", c.out, "dir", "output folder, created if missing");
    cli.option("--seed", c.seed, "", "random seed");
    cli.option("--threads", c.threads, "", "worker threads, 0 = all cores",
               std::pair{0, 4096});
    cli.option("--vtk-every", c.vtk_every, "steps", "steps between VTK snapshots, 0 = off",
               std::pair{0LL, std::numeric_limits<long long>::max()});
    cli.option("--quiet", c.quiet, "print only warnings and errors");
}

/// Runs a program body, turning exceptions into "PROGRAM: error: message" on `err`.
/// Returns the body's result, 2 for usage errors (CliError, InvalidParameter) and 1
/// for any other failure.
inline int run_main(std::string_view program, const std::function<int()>& body,
                    std::ostream& err = std::cerr) {
    try {
        return body();
    } catch (const CliError& e) {
        err << program << ": error: " << e.what() << '\n';
        return 2;
    } catch (const InvalidParameter& e) {
        err << program << ": error: " << e.what() << '\n';
        return 2;
    } catch (const std::exception& e) {
        err << program << ": error: " << e.what() << '\n';
        return 1;
    } catch (...) {
        err << program << ": error: unknown exception\n";
        return 1;
    }
}

}  // namespace bdem::app
