#pragma once
// Exception types used throughout bdem, plus small parameter-checking helpers.

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>

namespace bdem {

/// Base class of every error bdem reports.
class Error : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

/// A parameter (material, geometry, numerics, ...) is outside its valid range.
class InvalidParameter : public Error {
public:
    using Error::Error;
};

/// Throws InvalidParameter with a message like
/// "invalid parameter 'radius' = -0.001 m: must be > 0".
[[noreturn]] inline void throw_invalid(std::string_view parameter, double value,
                                       std::string_view valid_range,
                                       std::string_view unit = "") {
    std::ostringstream os;
    os.precision(17);
    os << "invalid parameter '" << parameter << "' = " << value;
    if (!unit.empty()) os << ' ' << unit;
    os << ": must be " << valid_range;
    throw InvalidParameter(os.str());
}

/// Requires a finite value > 0; returns it unchanged.
template <class T>
T require_positive(std::string_view name, T value, std::string_view unit = "") {
    const double v = static_cast<double>(value);
    if (!(v > 0.0) || !std::isfinite(v)) throw_invalid(name, v, "> 0", unit);
    return value;
}

/// Requires a finite value inside [lo, hi] / (lo, hi) / mixed, as selected by the
/// inclusive flags; returns it unchanged. The bounds take the type of `value`.
template <class T>
T require_range(std::string_view name, T value, std::type_identity_t<T> lo,
                std::type_identity_t<T> hi, bool lo_inclusive = true,
                bool hi_inclusive = true, std::string_view unit = "") {
    const double v = static_cast<double>(value);
    const double l = static_cast<double>(lo);
    const double h = static_cast<double>(hi);
    const bool ok = std::isfinite(v) && (lo_inclusive ? v >= l : v > l) &&
                    (hi_inclusive ? v <= h : v < h);
    if (!ok) {
        std::ostringstream os;
        os.precision(17);
        os << "in " << (lo_inclusive ? '[' : '(') << l << ", " << h
           << (hi_inclusive ? ']' : ')');
        throw_invalid(name, v, os.str(), unit);
    }
    return value;
}

}  // namespace bdem
