// DBR encode/decode. The value loops are templates over (source element, wire element) so that
// a camera frame is converted in one tight byte-swapping pass with no per-element dispatch.
#include "epics/server/dbr.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <string>
#include <type_traits>
#include <vector>

#include "epics/server/wire.h"

namespace alignd::epics::server::dbr {
namespace {

// Tables of libca's dbr_size[], dbr_value_size[], dbr_value_offset[] (facts B.3).
constexpr std::uint16_t kSize[39] = {40, 2,  4,  2,  1,  4,   8,  44, 6,  8,  6,  6,   8,
                                     16, 52, 16, 16, 16, 16,  16, 24, 44, 26, 44, 424, 20,
                                     40, 72, 44, 30, 52, 424, 22, 48, 88, 2,  2,  48,  40};
constexpr std::uint16_t kValueSize[39] = {40, 2,  4, 2, 1, 4, 8, 40, 2,  4, 2, 1, 4, 8, 40, 2, 4, 2,  1, 4,
                                          8,  40, 2, 4, 2, 1, 4, 8,  40, 2, 4, 2, 1, 4, 8,  2, 2, 40, 40};
constexpr std::uint16_t kValueOffset[39] = {0,  0,  0,  0,  0,  0,   0,  4,  4,  4,  4,  5,   4,
                                            8,  12, 14, 12, 14, 15,  12, 16, 4,  24, 40, 422, 19,
                                            36, 64, 4,  28, 48, 422, 21, 44, 80, 0,  0,  8,   0};

constexpr std::size_t kStringSize = 40;

template <class T>
void store_be(std::uint8_t* p, T v) {
    if constexpr (sizeof(T) == 1) {
        std::memcpy(p, &v, 1);
    } else if constexpr (sizeof(T) == 2) {
        std::uint16_t u;
        std::memcpy(&u, &v, 2);
        u = __builtin_bswap16(u);
        std::memcpy(p, &u, 2);
    } else if constexpr (sizeof(T) == 4) {
        std::uint32_t u;
        std::memcpy(&u, &v, 4);
        u = __builtin_bswap32(u);
        std::memcpy(p, &u, 4);
    } else {
        std::uint64_t u;
        std::memcpy(&u, &v, 8);
        u = __builtin_bswap64(u);
        std::memcpy(p, &u, 8);
    }
}

template <class T>
T load_be(const std::uint8_t* p) {
    T v;
    if constexpr (sizeof(T) == 1) {
        std::memcpy(&v, p, 1);
    } else if constexpr (sizeof(T) == 2) {
        std::uint16_t u;
        std::memcpy(&u, p, 2);
        u = __builtin_bswap16(u);
        std::memcpy(&v, &u, 2);
    } else if constexpr (sizeof(T) == 4) {
        std::uint32_t u;
        std::memcpy(&u, p, 4);
        u = __builtin_bswap32(u);
        std::memcpy(&v, &u, 4);
    } else {
        std::uint64_t u;
        std::memcpy(&u, p, 8);
        u = __builtin_bswap64(u);
        std::memcpy(&v, &u, 8);
    }
    return v;
}

// Numeric conversion as a C cast, except that floating values going to an integer are clamped
// (rsrv leaves overflow undefined; facts C.5 recommends clamping) and NaN becomes 0.
template <class D, class S>
D cvt(S s) {
    if constexpr (std::is_integral_v<D> && std::is_floating_point_v<S>) {
        if (std::isnan(s)) return 0;
        if (s >= static_cast<S>(std::numeric_limits<D>::max())) return std::numeric_limits<D>::max();
        if (s <= static_cast<S>(std::numeric_limits<D>::min())) return std::numeric_limits<D>::min();
        return static_cast<D>(s);
    } else if constexpr (std::is_same_v<D, float> && std::is_same_v<S, double>) {
        // Out of float's range the cast is undefined: saturate to infinity as IEEE rounding would.
        if (s > std::numeric_limits<float>::max()) return std::numeric_limits<float>::infinity();
        if (s < -std::numeric_limits<float>::max()) return -std::numeric_limits<float>::infinity();
        return static_cast<float>(s);
    } else {
        return static_cast<D>(s);
    }
}

bool parse_number(const std::string& s, double& out) {
    const char* b = s.c_str();
    char* end = nullptr;
    out = std::strtod(b, &end);
    if (end == b) return false;
    while (*end == ' ' || *end == '\t') ++end;
    return *end == '\0';
}

// Text for element i of a value, as rsrv formats a native field for DBR_STRING.
std::string format(const Value& v, std::size_t i, NativeType native, const Metadata& meta) {
    char buf[64];
    switch (native) {
        case NativeType::String:
            return v.as_string(i);
        case NativeType::Double:
        case NativeType::Float: {
            const double d = v.as_double(i);
            const int prec = meta.precision;
            if (prec >= 0 && prec <= 17 && std::fabs(d) < 1e16)
                std::snprintf(buf, sizeof buf, "%.*f", prec, d);
            else
                std::snprintf(buf, sizeof buf, "%.*e", std::clamp(prec, 0, 17), d);
            return buf;
        }
        case NativeType::Enum: {
            const auto idx = static_cast<std::size_t>(v.as_int(i));
            if (idx < meta.enum_strings.size()) return meta.enum_strings[idx];
            std::snprintf(buf, sizeof buf, "%zu", idx);
            return buf;
        }
        default:
            std::snprintf(buf, sizeof buf, "%d", v.as_int(i));
            return buf;
    }
}

void put_string(std::uint8_t* p, std::string_view s, std::size_t room) {
    std::memset(p, 0, room);
    std::memcpy(p, s.data(), std::min(s.size(), room - 1));
}

// Writes n elements of wire type D from the value's elements of type S.
template <class D, class S>
void write_span(std::uint8_t* out, std::span<const S> src, std::uint32_t n) {
    const std::size_t have = std::min<std::size_t>(src.size(), n);
    if constexpr (std::is_same_v<S, std::string>) {
        for (std::size_t i = 0; i < have; ++i) {
            double d = 0;
            parse_number(src[i], d);
            store_be<D>(out + i * sizeof(D), cvt<D>(d));
        }
    } else {
        const S* s = src.data();
        for (std::size_t i = 0; i < have; ++i) store_be<D>(out + i * sizeof(D), cvt<D>(s[i]));
    }
    if (have < n) std::memset(out + have * sizeof(D), 0, (n - have) * sizeof(D));
}

template <class D>
bool write_numbers(std::uint8_t* out, const Value& v, std::uint32_t n) {
    switch (v.kind()) {
        case Value::Kind::Double:
        case Value::Kind::DoubleArray:
            write_span<D>(out, v.elements<double>(), n);
            return true;
        case Value::Kind::Int32:
        case Value::Kind::Int32Array:
            write_span<D>(out, v.elements<std::int32_t>(), n);
            return true;
        case Value::Kind::FloatArray:
            write_span<D>(out, v.elements<float>(), n);
            return true;
        case Value::Kind::Int16Array:
            write_span<D>(out, v.elements<std::int16_t>(), n);
            return true;
        case Value::Kind::UInt16Array:
            write_span<D>(out, v.elements<std::uint16_t>(), n);
            return true;
        case Value::Kind::UInt8Array:
            write_span<D>(out, v.elements<std::uint8_t>(), n);
            return true;
        case Value::Kind::String:
        case Value::Kind::StringArray: {
            const auto s = v.elements<std::string>();
            double d = 0;
            for (std::size_t i = 0; i < std::min<std::size_t>(s.size(), n); ++i)
                if (!parse_number(s[i], d)) return false;
            write_span<D>(out, s, n);
            return true;
        }
    }
    return false;
}

bool write_values(std::uint8_t* out, std::uint16_t base, std::uint32_t n, const Value& v, NativeType native,
                  const Metadata& meta) {
    switch (base) {
        case 0: {
            const std::size_t have = std::min<std::size_t>(v.count(), n);
            for (std::size_t i = 0; i < have; ++i)
                put_string(out + i * kStringSize, format(v, i, native, meta), kStringSize);
            if (have < n) std::memset(out + have * kStringSize, 0, (n - have) * kStringSize);
            return true;
        }
        case 1:
            return write_numbers<std::int16_t>(out, v, n);
        case 2:
            return write_numbers<float>(out, v, n);
        case 3:
            return write_numbers<std::uint16_t>(out, v, n);
        case 4:
            return write_numbers<std::uint8_t>(out, v, n);
        case 5:
            return write_numbers<std::int32_t>(out, v, n);
        default:
            return write_numbers<double>(out, v, n);
    }
}

// The six display/alarm limits (and two control limits) in DBR order, converted to wire type D.
template <class D>
void write_limits(std::uint8_t* p, const Metadata& m, bool ctrl) {
    const double lim[8] = {m.display_high, m.display_low, m.alarm_high,   m.warning_high,
                           m.warning_low,  m.alarm_low,   m.control_high, m.control_low};
    for (int k = 0; k < (ctrl ? 8 : 6); ++k) store_be<D>(p + k * sizeof(D), cvt<D>(lim[k]));
}

void write_gr(std::uint8_t* out, std::uint16_t base, bool ctrl, const Metadata& m) {
    if (base == 3) {  // GR/CTRL_ENUM: no_str and 16 states of 26 characters
        const std::size_t no_str = std::min<std::size_t>(m.enum_strings.size(), 16);
        store_be<std::int16_t>(out + 4, static_cast<std::int16_t>(no_str));
        for (std::size_t i = 0; i < no_str; ++i) put_string(out + 6 + 26 * i, m.enum_strings[i], 26);
        return;
    }
    const bool fp = base == 2 || base == 6;
    if (fp) store_be<std::int16_t>(out + 4, m.precision);
    const std::size_t units = fp ? 8 : 4;
    put_string(out + units, m.units, 8);
    std::uint8_t* lim = out + units + 8;
    switch (base) {
        case 1:
            write_limits<std::int16_t>(lim, m, ctrl);
            break;
        case 2:
            write_limits<float>(lim, m, ctrl);
            break;
        case 4:
            write_limits<std::uint8_t>(lim, m, ctrl);
            break;
        case 5:
            write_limits<std::int32_t>(lim, m, ctrl);
            break;
        case 6:
            write_limits<double>(lim, m, ctrl);
            break;
        default:
            break;
    }
}

constexpr std::uint32_t kPosixAtEpicsEpoch = 631152000u;

void write_stamp(std::uint8_t* p, Timestamp t) {
    const auto ns = std::chrono::duration_cast<std::chrono::nanoseconds>(t.time_since_epoch()).count();
    const long long sec = ns / 1000000000LL - kPosixAtEpicsEpoch;
    store_be<std::uint32_t>(p, sec > 0 ? static_cast<std::uint32_t>(sec) : 0u);
    store_be<std::uint32_t>(p + 4, static_cast<std::uint32_t>(ns % 1000000000LL));
}

// Reads n wire elements of type W into the canonical vector of D.
template <class D, class W>
std::vector<D> read_span(std::span<const std::uint8_t> p, std::uint32_t n) {
    std::vector<D> out(n);
    const std::uint8_t* b = p.data();
    for (std::uint32_t i = 0; i < n; ++i) out[i] = cvt<D>(load_be<W>(b + i * sizeof(W)));
    return out;
}

template <class D>
std::vector<D> read_numbers(std::uint16_t type, std::span<const std::uint8_t> p, std::uint32_t n) {
    switch (type) {
        case 1:
            return read_span<D, std::int16_t>(p, n);
        case 2:
            return read_span<D, float>(p, n);
        case 3:
            return read_span<D, std::uint16_t>(p, n);
        case 4:
            return read_span<D, std::uint8_t>(p, n);
        case 5:
            return read_span<D, std::int32_t>(p, n);
        default:
            return read_span<D, double>(p, n);
    }
}

std::string wire_string(const std::uint8_t* p, std::size_t room) {
    const void* z = std::memchr(p, 0, room);
    return std::string(reinterpret_cast<const char*>(p), z ? static_cast<const std::uint8_t*>(z) - p : room);
}

}  // namespace

std::size_t size_n(std::uint16_t type, std::uint32_t n) {
    return kSize[type] + (n > 1 ? std::size_t(n - 1) * kValueSize[type] : 0);
}

bool encode(std::uint8_t* out, std::uint16_t type, std::uint32_t n, const PvState& st, NativeType native) {
    const std::size_t size = size_n(type, n);
    const std::size_t padded = wire::align8(size);
    const std::uint16_t off = kValueOffset[type];
    std::memset(out, 0, off);
    std::memset(out + size, 0, padded - size);
    const Metadata& m = *st.meta;
    if (type == CLASS_NAME) {
        put_string(out, m.class_name, kStringSize);
        return true;
    }
    const std::uint32_t elems = std::max<std::uint32_t>(n, 1);
    std::uint16_t base = type % 7;
    if (type == STSACK_STRING) {
        base = 0;
    }
    if (type >= 7) {
        store_be<std::uint16_t>(out, st.alarm.status);
        store_be<std::uint16_t>(out + 2, static_cast<std::uint16_t>(st.alarm.severity));
    }
    const std::uint16_t family = type <= 34 ? type / 7 : 1;
    if (family == 2) write_stamp(out + 4, st.stamp);
    if ((family == 3 || family == 4) && base != 0) write_gr(out, base, family == 4, m);
    if (!write_values(out + off, base, elems, st.value, native, m)) {
        std::memset(out, 0, padded);
        return false;
    }
    return true;
}

std::uint32_t decode_put(std::uint16_t type, std::uint32_t n, std::span<const std::uint8_t> payload,
                         NativeType native, std::size_t max_count, const Metadata& meta, Value& out) {
    if (type > 6) return wire::eca::BADTYPE;
    if (n == 0 || n > max_count) return wire::eca::BADCOUNT;
    const bool array = max_count > 1;
    if (type == 0) {  // strings: parse per element into the native type
        // libca sends a single string trimmed to strlen + 1 (padded to 8), not 40 bytes.
        if (payload.size() < (n - 1) * kStringSize + 1) return wire::eca::BADCOUNT;
        std::vector<std::string> s(n);
        for (std::uint32_t i = 0; i < n; ++i) {
            const std::size_t at = i * kStringSize;
            s[i] = wire_string(payload.data() + at, std::min(kStringSize, payload.size() - at));
        }
        if (native == NativeType::String) {
            out = array ? Value(std::move(s)) : Value(std::move(s[0]));
            return wire::eca::NORMAL;
        }
        try {
            out =
                to_native(native, max_count, array ? Value(std::move(s)) : Value(std::move(s[0])), meta, {});
        } catch (const ServerError&) {
            return wire::eca::PUTFAIL;
        }
        return wire::eca::NORMAL;
    }
    if (payload.size() < size_n(type, n)) return wire::eca::BADCOUNT;
    switch (native) {
        case NativeType::String: {
            // A number written to a string PV: plain text of the number.
            std::vector<double> d = read_numbers<double>(type, payload, n);
            std::vector<std::string> s(n);
            char buf[64];
            for (std::uint32_t i = 0; i < n; ++i) {
                if (type == 2 || type == 6)
                    std::snprintf(buf, sizeof buf, "%g", d[i]);
                else
                    std::snprintf(buf, sizeof buf, "%.0f", d[i]);
                s[i] = buf;
            }
            out = array ? Value(std::move(s)) : Value(std::move(s[0]));
            return wire::eca::NORMAL;
        }
        case NativeType::Double: {
            auto v = read_numbers<double>(type, payload, n);
            out = array ? Value(std::move(v)) : Value(v[0]);
            return wire::eca::NORMAL;
        }
        case NativeType::Float: {
            auto v = read_numbers<float>(type, payload, n);
            out = array ? Value(std::move(v)) : Value(static_cast<double>(v[0]));
            return wire::eca::NORMAL;
        }
        case NativeType::Long: {
            auto v = read_numbers<std::int32_t>(type, payload, n);
            out = array ? Value(std::move(v)) : Value(v[0]);
            return wire::eca::NORMAL;
        }
        case NativeType::Short: {
            auto v = read_numbers<std::int16_t>(type, payload, n);
            out = array ? Value(std::move(v)) : Value(std::int32_t{v[0]});
            return wire::eca::NORMAL;
        }
        case NativeType::Char: {
            auto v = read_numbers<std::uint8_t>(type, payload, n);
            out = array ? Value(std::move(v)) : Value(std::int32_t{v[0]});
            return wire::eca::NORMAL;
        }
        case NativeType::Enum: {
            auto v = read_numbers<std::uint16_t>(type, payload, n);
            out = array ? Value(std::move(v)) : Value(std::int32_t{v[0]});
            return wire::eca::NORMAL;
        }
    }
    return wire::eca::BADTYPE;
}

}  // namespace alignd::epics::server::dbr
