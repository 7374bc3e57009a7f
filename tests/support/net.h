// Test support: free loopback ports, so that concurrent test runs never collide.
#pragma once

#include <cstdint>

namespace alignd::test {

// A TCP port on 127.0.0.1 that was free a moment ago (bound, read back, released). When
// `also_udp` is true, the same number is also free for UDP (the CA server uses both).
std::uint16_t free_port(bool also_udp = true);

}  // namespace alignd::test
