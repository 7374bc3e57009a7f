// Value: an immutable scalar or shared array (epics/server.h).
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>

#include "epics/server.h"

namespace alignd::epics {
namespace {

template <class T>
double element_as_double(const T& x) {
    if constexpr (std::is_same_v<T, std::string>) {
        char* end = nullptr;
        const double d = std::strtod(x.c_str(), &end);
        return end == x.c_str() ? std::numeric_limits<double>::quiet_NaN() : d;
    } else {
        return static_cast<double>(x);
    }
}

std::int32_t clamp_int(double d) {
    if (std::isnan(d)) return 0;
    if (d >= 2147483647.0) return std::numeric_limits<std::int32_t>::max();
    if (d <= -2147483648.0) return std::numeric_limits<std::int32_t>::min();
    return static_cast<std::int32_t>(d);
}

}  // namespace

Value::Value(std::vector<double> v) : v_(std::make_shared<const std::vector<double>>(std::move(v))) {}
Value::Value(std::vector<float> v) : v_(std::make_shared<const std::vector<float>>(std::move(v))) {}
Value::Value(std::vector<std::int32_t> v)
    : v_(std::make_shared<const std::vector<std::int32_t>>(std::move(v))) {}
Value::Value(std::vector<std::int16_t> v)
    : v_(std::make_shared<const std::vector<std::int16_t>>(std::move(v))) {}
Value::Value(std::vector<std::uint16_t> v)
    : v_(std::make_shared<const std::vector<std::uint16_t>>(std::move(v))) {}
Value::Value(std::vector<std::uint8_t> v)
    : v_(std::make_shared<const std::vector<std::uint8_t>>(std::move(v))) {}
Value::Value(std::vector<std::string> v)
    : v_(std::make_shared<const std::vector<std::string>>(std::move(v))) {}

template <class T>
std::span<const T> Value::elements() const {
    if constexpr (std::is_same_v<T, double> || std::is_same_v<T, std::int32_t> ||
                  std::is_same_v<T, std::string>) {
        if (const T* s = std::get_if<T>(&v_)) return {s, 1};
    }
    if (const auto* a = std::get_if<Arr<T>>(&v_)) return {(*a)->data(), (*a)->size()};
    return {};
}

template std::span<const double> Value::elements<double>() const;
template std::span<const float> Value::elements<float>() const;
template std::span<const std::int32_t> Value::elements<std::int32_t>() const;
template std::span<const std::int16_t> Value::elements<std::int16_t>() const;
template std::span<const std::uint16_t> Value::elements<std::uint16_t>() const;
template std::span<const std::uint8_t> Value::elements<std::uint8_t>() const;
template std::span<const std::string> Value::elements<std::string>() const;

std::size_t Value::count() const {
    return std::visit(
        [](const auto& x) -> std::size_t {
            using X = std::decay_t<decltype(x)>;
            if constexpr (std::is_same_v<X, double> || std::is_same_v<X, std::int32_t> ||
                          std::is_same_v<X, std::string>)
                return 1;
            else
                return x->size();
        },
        v_);
}

double Value::as_double(std::size_t i) const {
    return std::visit(
        [i](const auto& x) -> double {
            using X = std::decay_t<decltype(x)>;
            if constexpr (std::is_same_v<X, double> || std::is_same_v<X, std::int32_t> ||
                          std::is_same_v<X, std::string>)
                return i == 0 ? element_as_double(x) : 0.0;
            else
                return i < x->size() ? element_as_double((*x)[i]) : 0.0;
        },
        v_);
}

std::int32_t Value::as_int(std::size_t i) const {
    if (const auto* s = std::get_if<std::int32_t>(&v_)) return i == 0 ? *s : 0;
    if (const auto* a = std::get_if<Arr<std::int32_t>>(&v_)) return i < (*a)->size() ? (**a)[i] : 0;
    return clamp_int(as_double(i));
}

std::string Value::as_string(std::size_t i) const {
    if (const auto* s = std::get_if<std::string>(&v_)) return i == 0 ? *s : std::string();
    if (const auto* a = std::get_if<Arr<std::string>>(&v_))
        return i < (*a)->size() ? (**a)[i] : std::string();
    const Kind k = kind();
    char buf[64];
    if (k == Kind::Double || k == Kind::DoubleArray || k == Kind::FloatArray)
        std::snprintf(buf, sizeof buf, "%.17g", as_double(i));
    else
        std::snprintf(buf, sizeof buf, "%d", as_int(i));
    return buf;
}

bool Value::operator==(const Value& other) const {
    if (v_.index() != other.v_.index()) return false;
    return std::visit(
        [&other](const auto& x) -> bool {
            using X = std::decay_t<decltype(x)>;
            const auto& y = std::get<X>(other.v_);
            if constexpr (std::is_same_v<X, double> || std::is_same_v<X, std::int32_t> ||
                          std::is_same_v<X, std::string>)
                return x == y;
            else
                return x == y || *x == *y;
        },
        v_);
}

}  // namespace alignd::epics
