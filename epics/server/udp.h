// Internal: answers a UDP datagram of name searches (facts C.2 SEARCH, C.3 step 2).
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "epics/server/registry.h"

namespace alignd::epics::server {

// The reply datagrams for `request` (none when no PV of it is served here). Each starts with a
// VERSION carrying the request's sequence number and stays below ~1 kB, as rsrv's do.
std::vector<std::vector<std::uint8_t>> answer_search(std::span<const std::uint8_t> request,
                                                     const Registry& registry, std::uint16_t tcp_port);

// A beacon (CA_PROTO_RSRV_IS_UP) announcing `tcp_port`.
std::vector<std::uint8_t> beacon(std::uint16_t tcp_port, std::uint32_t counter);

}  // namespace alignd::epics::server
