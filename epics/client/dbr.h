// Decoding and encoding of DBR buffers (facts B.3/B.4) into the client's value types. libca hands
// callbacks a buffer in host byte order laid out as the C structs of db_access.h; offsets come from
// the dbr_value_offset table so that every family (plain, STS, TIME, GR, CTRL) decodes the same way.
#pragma once

#include <cstring>
#include <string>
#include <type_traits>
#include <vector>

#include "epics/ca_api.h"
#include "epics/client.h"

namespace alignd::epics::detail {

template <class T>
struct is_vector : std::false_type {};
template <class E>
struct is_vector<std::vector<E>> : std::true_type {
    using element = E;
};

template <class T>
struct element_of {
    using type = T;
};
template <class E>
struct element_of<std::vector<E>> {
    using type = E;
};

template <class T>
inline constexpr bool is_number_v =
    std::is_same_v<T, double> || std::is_same_v<T, float> || std::is_same_v<T, std::int32_t> ||
    std::is_same_v<T, std::int16_t> || std::is_same_v<T, std::uint16_t> || std::is_same_v<T, std::uint8_t>;

// The DBR base type (0..6) to request for element type E from a channel of native type `native`.
template <class E>
long request_base(FieldType native) {
    using namespace ca;
    if constexpr (std::is_same_v<E, double>)
        return DBR_DOUBLE;
    else if constexpr (std::is_same_v<E, float>)
        return DBR_FLOAT;
    else if constexpr (std::is_same_v<E, std::int32_t>)
        return DBR_LONG;
    else if constexpr (std::is_same_v<E, std::int16_t>)
        return DBR_SHORT;
    else if constexpr (std::is_same_v<E, std::uint8_t>)
        return DBR_CHAR;
    else if constexpr (std::is_same_v<E, std::string>)
        return DBR_STRING;
    else if constexpr (std::is_same_v<E, std::uint16_t>) {
        // CA has no unsigned 16-bit type: an enum travels as DBR_ENUM, a short's bits as DBR_SHORT,
        // anything wider as DBR_LONG so that values above 32767 survive the server's conversion.
        if (native == FieldType::Enum) return DBR_ENUM;
        if (native == FieldType::Short || native == FieldType::Char || native == FieldType::Unknown)
            return DBR_SHORT;
        return DBR_LONG;
    } else
        static_assert(sizeof(E) == 0, "unsupported CA value type");
}

template <class V>
V load(const unsigned char* p) {
    V v;
    std::memcpy(&v, p, sizeof v);
    return v;
}

// Element i of a buffer of DBR `type`, converted to the number E.
template <class E>
E number_at(long type, const unsigned char* values, long i) {
    switch (type % 7) {
        case ca::DBR_SHORT:
            return static_cast<E>(load<std::int16_t>(values + 2 * i));
        case ca::DBR_FLOAT:
            return static_cast<E>(load<float>(values + 4 * i));
        case ca::DBR_ENUM:
            return static_cast<E>(load<std::uint16_t>(values + 2 * i));
        case ca::DBR_CHAR:
            return static_cast<E>(values[i]);
        case ca::DBR_LONG:
            return static_cast<E>(load<std::int32_t>(values + 4 * i));
        case ca::DBR_DOUBLE:
            return static_cast<E>(load<double>(values + 8 * i));
        default:
            return E{};
    }
}

inline std::string string_at(const unsigned char* values, long i) {
    const char* s = reinterpret_cast<const char*>(values + ca::MAX_STRING_SIZE * i);
    return std::string(s, strnlen(s, ca::MAX_STRING_SIZE));
}

// True when element type E has the same bits as the wire element of `type`, so a memcpy suffices.
template <class E>
bool same_layout(long type) {
    switch (type % 7) {
        case ca::DBR_SHORT:
        case ca::DBR_ENUM:
            return std::is_same_v<E, std::int16_t> || std::is_same_v<E, std::uint16_t>;
        case ca::DBR_FLOAT:
            return std::is_same_v<E, float>;
        case ca::DBR_CHAR:
            return std::is_same_v<E, std::uint8_t>;
        case ca::DBR_LONG:
            return std::is_same_v<E, std::int32_t>;
        case ca::DBR_DOUBLE:
            return std::is_same_v<E, double>;
        default:
            return false;
    }
}

inline std::chrono::system_clock::time_point to_time_point(const ca::epicsTimeStamp& ts) {
    if (ts.secPastEpoch == 0 && ts.nsec == 0) return {};
    const auto s =
        std::chrono::seconds(static_cast<std::int64_t>(ts.secPastEpoch) + ca::POSIX_TIME_AT_EPICS_EPOCH);
    return std::chrono::system_clock::time_point(
        std::chrono::duration_cast<std::chrono::system_clock::duration>(s +
                                                                        std::chrono::nanoseconds(ts.nsec)));
}

// Fills `out` from a DBR buffer of any family. Throws nothing; an impossible conversion (a number
// asked of a string buffer) yields a value-initialized element.
template <class T>
void decode(long type, long count, const void* dbr, Timed<T>& out) {
    const auto* base = static_cast<const unsigned char*>(dbr);
    const long family = type / 7;
    if (family != ca::FAMILY_PLAIN) {
        const auto head = load<ca::dbr_head>(base);
        out.alarm_status = head.status;
        out.severity = static_cast<AlarmSeverity>(head.severity);
    }
    if (family == ca::FAMILY_TIME) out.stamp = to_time_point(load<ca::epicsTimeStamp>(base + 4));
    const unsigned char* values = base + ca::dbr_value_offset[type];
    using E = typename element_of<T>::type;
    if constexpr (is_vector<T>::value) {
        out.value.resize(static_cast<std::size_t>(count));
        if constexpr (is_number_v<E>) {
            if (same_layout<E>(type)) {
                std::memcpy(out.value.data(), values, sizeof(E) * static_cast<std::size_t>(count));
            } else if (type % 7 != ca::DBR_STRING) {
                for (long i = 0; i < count; ++i) out.value[i] = number_at<E>(type, values, i);
            }
        } else {
            for (long i = 0; i < count; ++i) out.value[i] = string_at(values, i);
        }
    } else if constexpr (std::is_same_v<T, std::string>) {
        if (type % 7 == ca::DBR_STRING) out.value = string_at(values, 0);
    } else if constexpr (std::is_same_v<T, EnumValue>) {
        if (count < 1) return;
        out.value.index = number_at<std::uint16_t>(type, values, 0);
        if (type == ca::dbr_code(ca::DBR_ENUM, ca::FAMILY_CTRL) ||
            type == ca::dbr_code(ca::DBR_ENUM, ca::FAMILY_GR)) {
            const auto n = load<std::int16_t>(base + 4);
            if (out.value.index < n && out.value.index < ca::MAX_ENUM_STATES) {
                const char* s =
                    reinterpret_cast<const char*>(base + 6 + ca::MAX_ENUM_STRING_SIZE * out.value.index);
                out.value.text.assign(s, strnlen(s, ca::MAX_ENUM_STRING_SIZE));
                return;
            }
        }
        out.value.text = std::to_string(out.value.index);
    } else {
        if (count >= 1 && type % 7 != ca::DBR_STRING) out.value = number_at<T>(type, values, 0);
    }
}

}  // namespace alignd::epics::detail
