// Test support: a hand-written CA client speaking raw protocol 4.13 over TCP and UDP, to check
// the server's replies byte by byte, independently of libca.
#pragma once

#include <chrono>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "epics/server/wire.h"

namespace alignd::test {

struct RawMessage {
    epics::server::wire::Header h;
    std::vector<std::uint8_t> payload;
};

class RawClient {
public:
    explicit RawClient(std::uint16_t tcp_port);
    ~RawClient();
    RawClient(const RawClient&) = delete;
    RawClient& operator=(const RawClient&) = delete;

    // VERSION, CLIENT_NAME, HOST_NAME as libca sends them; consumes the server's VERSION.
    void handshake(const std::string& host = "testhost", const std::string& user = "tester");
    void send(std::uint16_t cmd, std::uint16_t data_type, std::uint32_t count, std::uint32_t p1,
              std::uint32_t p2, const std::vector<std::uint8_t>& payload = {});
    void send_raw(const std::vector<std::uint8_t>& bytes);
    // The next message, or nothing within `timeout`. Throws when the server closed the circuit.
    std::optional<RawMessage> recv(std::chrono::milliseconds timeout = std::chrono::milliseconds(5000));
    // The next message with command `cmd`, skipping others (e.g. ACCESS_RIGHTS updates).
    RawMessage expect(std::uint16_t cmd, std::chrono::milliseconds timeout = std::chrono::milliseconds(5000));
    // True when the server closed the connection within `timeout`.
    bool closed_by_server(std::chrono::milliseconds timeout = std::chrono::milliseconds(5000));

    struct Created {
        std::uint32_t sid = 0;
        std::uint16_t type = 0;
        std::uint32_t count = 0;
        std::uint32_t rights = 0;
    };
    // CREATE_CHAN; checks that ACCESS_RIGHTS comes first, then the reply.
    Created create(const std::string& name, std::uint32_t cid);

    int fd() const { return fd_; }

private:
    bool fill(std::size_t n, std::chrono::milliseconds timeout);
    int fd_ = -1;
    std::vector<std::uint8_t> buf_;
};

// Payload of a name: NUL-terminated, padded to 8.
std::vector<std::uint8_t> name_payload(const std::string& name);
// UDP: a VERSION + SEARCH datagram for `name`, and the replies seen within `timeout`.
std::vector<RawMessage> udp_search(std::uint16_t udp_port, const std::string& name, std::uint32_t search_id,
                                   std::chrono::milliseconds timeout = std::chrono::milliseconds(1000));

}  // namespace alignd::test
