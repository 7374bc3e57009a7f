// By hand: would a CA repeater (beacons reaching libca) shorten reconnection after a server
// restart? A minimal repeater runs in the test (REPEATER_REGISTER -> REPEATER_CONFIRM, every other
// datagram forwarded to the registered clients) and the server's beacons go to it.
#include <catch2/catch.hpp>

#include <arpa/inet.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstring>
#include <thread>
#include <vector>

#include "tests/epics/client/loopback.h"

using namespace alignd::epics;

namespace {

class MiniRepeater {
public:
    explicit MiniRepeater(std::uint16_t port) {
        fd_ = ::socket(AF_INET, SOCK_DGRAM, 0);
        sockaddr_in a{};
        a.sin_family = AF_INET;
        a.sin_port = htons(port);
        a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
        REQUIRE(::bind(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0);
        thread_ = std::thread([this] { run(); });
    }
    ~MiniRepeater() {
        stop_ = true;
        thread_.join();
        ::close(fd_);
    }
    int registered() const { return registered_; }
    int forwarded() const { return forwarded_; }

private:
    void run() {
        std::vector<sockaddr_in> clients;
        std::uint8_t buf[2048];
        while (!stop_) {
            pollfd p{fd_, POLLIN, 0};
            if (::poll(&p, 1, 50) <= 0) continue;
            sockaddr_in from{};
            socklen_t len = sizeof from;
            const ssize_t n = ::recvfrom(fd_, buf, sizeof buf, 0, reinterpret_cast<sockaddr*>(&from), &len);
            if (n < 0 || (n > 0 && n < 16)) continue;
            const std::uint16_t cmd = n == 0 ? 24 : std::uint16_t(buf[0] << 8 | buf[1]);
            // REPEATER_REGISTER, or the empty datagram libca sends for it: confirm with the
            // client's address.
            if (cmd == 24) {
                std::uint8_t c[16] = {};
                c[1] = 17;
                std::memcpy(c + 12, &from.sin_addr, 4);
                ::sendto(fd_, c, sizeof c, 0, reinterpret_cast<sockaddr*>(&from), len);
                if (std::none_of(clients.begin(), clients.end(), [&](const sockaddr_in& c) {
                        return c.sin_port == from.sin_port && c.sin_addr.s_addr == from.sin_addr.s_addr;
                    })) {
                    clients.push_back(from);
                    ++registered_;
                }
                continue;
            }
            for (const auto& c : clients) {
                ::sendto(fd_, buf, std::size_t(n), 0, reinterpret_cast<const sockaddr*>(&c), sizeof c);
                ++forwarded_;
            }
        }
    }
    int fd_ = -1;
    std::atomic<bool> stop_{false};
    std::atomic<int> registered_{0}, forwarded_{0};
    std::thread thread_;
};

}  // namespace

TEST_CASE("Reconnection time after a server restart with beacons relayed by a repeater",
          "[.][repeater-probe]") {
    const std::uint16_t rport = alignd::test::free_port();
    setenv("EPICS_CA_REPEATER_PORT", std::to_string(rport).c_str(), 1);
    MiniRepeater repeater(rport);
    const std::uint16_t port = alignd::test::free_port();
    auto cfg = [&] {
        return alignd::test::loopback_server_config(port).beacon_addresses(
            {"127.0.0.1:" + std::to_string(rport)});
    };
    auto server = std::make_unique<Server>(cfg());
    server->add("R:value", SharedPV(NativeType::Double, 1, 1.0));
    Context ctx(alignd::test::loopback_client_config(port));
    Channel ch(ctx, "R:value");
    ch.wait_connected(5.0);
    // libca registers with the repeater 10 s after the context starts; beacons settle meanwhile.
    for (int i = 0; i < 150 && repeater.registered() == 0; ++i)
        std::this_thread::sleep_for(std::chrono::milliseconds(100));
    std::this_thread::sleep_for(std::chrono::seconds(1));
    server.reset();
    const auto t0 = std::chrono::steady_clock::now();
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    server = std::make_unique<Server>(cfg());
    server->add("R:value", SharedPV(NativeType::Double, 1, 1.0));
    ch.wait_connected(30.0);
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    WARN("registered " << repeater.registered() << ", forwarded " << repeater.forwarded()
                       << ", reconnected after " << s << " s");
    unsetenv("EPICS_CA_REPEATER_PORT");
}
