#include "epics/server/udp.h"

#include <cstring>
#include <string>

#include "epics/server/wire.h"

namespace alignd::epics::server {

std::vector<std::vector<std::uint8_t>> answer_search(std::span<const std::uint8_t> request,
                                                     const Registry& registry, std::uint16_t tcp_port) {
    std::vector<std::vector<std::uint8_t>> replies;
    std::vector<std::uint8_t> cur;
    std::uint32_t sequence = 0;
    auto start = [&] {
        cur.assign(16, 0);
        wire::write_header16(cur.data(), wire::cmd::VERSION, 0, 1, wire::kMinorVersion, sequence, 0);
    };
    std::size_t pos = 0;
    // Old clients did not pad search names to 8 bytes: accept unaligned payloads here.
    constexpr std::size_t kMaxUdpPayload = 16 * 1024;
    while (pos < request.size()) {
        const auto p = wire::parse_frame(request.subspan(pos), kMaxUdpPayload, false);
        if (p.status != wire::Frame::Ok) break;
        pos += p.consumed;
        const auto& h = p.header;
        if (h.command == wire::cmd::VERSION) {
            sequence = h.p1;
            continue;
        }
        if (h.command != wire::cmd::SEARCH) continue;
        const auto* b = reinterpret_cast<const char*>(p.payload.data());
        const void* z = std::memchr(b, 0, p.payload.size());
        const std::string name(b, z ? static_cast<const char*>(z) - b : p.payload.size());
        if (name.empty() || !registry.find(name)) continue;  // never NOT_FOUND over UDP
        if (cur.empty()) start();
        const std::size_t at = cur.size();
        cur.resize(at + 24, 0);
        wire::write_header16(cur.data() + at, wire::cmd::SEARCH, 8, tcp_port, 0, 0xFFFFFFFFu, h.p2);
        wire::put16(cur.data() + at + 16, wire::kMinorVersion);
        if (cur.size() > 1000) {
            replies.push_back(std::move(cur));
            cur.clear();
        }
    }
    if (!cur.empty()) replies.push_back(std::move(cur));
    return replies;
}

std::vector<std::uint8_t> beacon(std::uint16_t tcp_port, std::uint32_t counter) {
    std::vector<std::uint8_t> b(16, 0);
    wire::write_header16(b.data(), wire::cmd::RSRV_IS_UP, 0, wire::kMinorVersion, tcp_port, counter, 0);
    return b;
}

}  // namespace alignd::epics::server
