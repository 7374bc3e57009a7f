// Internal: DBR payload encoding (server -> client) and decoding of put payloads (client ->
// server), with the conversions rsrv performs (channel-access-facts.md B.3, B.4, C.5).
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>

#include "epics/server/pv_state.h"

namespace alignd::epics::server::dbr {

inline constexpr std::uint16_t kLastType = 38;
inline constexpr std::uint16_t PUT_ACKT = 35, PUT_ACKS = 36, STSACK_STRING = 37, CLASS_NAME = 38;

// dbr_size_n of libca: room for max(n, 1) elements. Requires type <= 38.
std::size_t size_n(std::uint16_t type, std::uint32_t n);
// Types a client may read (everything but PUT_ACKT/PUT_ACKS).
inline bool readable(std::uint16_t type) {
    return type <= kLastType && type != PUT_ACKT && type != PUT_ACKS;
}

// Writes size_n(type, n) bytes of DBR data followed by zero padding up to the next multiple of 8
// into `out` (which has room for that). Elements the PV does not have are zero. Returns false
// (leaving `out` zeroed) when a string cannot be converted to the requested number type.
bool encode(std::uint8_t* out, std::uint16_t type, std::uint32_t n, const PvState& st, NativeType native);

// Converts a put payload of `n` elements of plain type `type` (0..6) into the canonical form
// of the PV. Returns an ECA code: NORMAL, BADTYPE, BADCOUNT, PUTFAIL (unparsable string).
std::uint32_t decode_put(std::uint16_t type, std::uint32_t n, std::span<const std::uint8_t> payload,
                         NativeType native, std::size_t max_count, const Metadata& meta, Value& out);

}  // namespace alignd::epics::server::dbr
