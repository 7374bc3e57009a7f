#include "tests/support/net.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <stdexcept>
#include <string>

namespace alignd::test {
namespace {

// Binds a socket of `type` to 127.0.0.1:port (0 = any) and returns the bound port, or 0.
std::uint16_t try_bind(int type, std::uint16_t port) {
    const int fd = ::socket(AF_INET, type, 0);
    if (fd < 0) throw std::runtime_error("free_port: socket() failed");
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    a.sin_port = htons(port);
    std::uint16_t result = 0;
    if (::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0) {
        socklen_t len = sizeof a;
        if (::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len) == 0) result = ntohs(a.sin_port);
    }
    ::close(fd);
    return result;
}

}  // namespace

std::uint16_t free_port(bool also_udp) {
    for (int attempt = 0; attempt < 200; ++attempt) {
        const std::uint16_t p = try_bind(SOCK_STREAM, 0);
        if (p == 0) continue;
        if (!also_udp || try_bind(SOCK_DGRAM, p) == p) return p;
    }
    throw std::runtime_error("free_port: no free loopback port after 200 attempts");
}

}  // namespace alignd::test
