// Joe and Kuo's direction numbers (new-joe-kuo-6.21201), first 1024 dimensions. Internal to sobol.cpp.
#pragma once

#include <cstdint>

namespace alignd::sampling::detail {

inline constexpr int kJoeKuoMaxDegree = 13;
inline constexpr int kJoeKuoRows = 1023;  // dimensions 2 .. kJoeKuoRows + 1

struct JoeKuoRow {
    std::uint16_t s;  // degree of the primitive polynomial
    std::uint32_t a;  // its interior coefficients, as a bit field
    std::uint32_t m[kJoeKuoMaxDegree];  // initial direction numbers m_1 .. m_s
};

extern const JoeKuoRow kJoeKuo[kJoeKuoRows];

}  // namespace alignd::sampling::detail
