#include "tests/epics/server/raw_client.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cstring>
#include <stdexcept>

namespace alignd::test {

namespace wire = epics::server::wire;

namespace {

sockaddr_in loopback(std::uint16_t port) {
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(port);
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    return a;
}

std::vector<std::uint8_t> encode(std::uint16_t cmd, std::uint16_t dt, std::uint32_t count, std::uint32_t p1,
                                 std::uint32_t p2, const std::vector<std::uint8_t>& payload) {
    std::vector<std::uint8_t> m(24 + payload.size());
    const std::size_t hs = wire::write_header(m.data(), cmd, payload.size(), dt, count, p1, p2);
    m.resize(hs + payload.size());
    if (!payload.empty()) std::memcpy(m.data() + hs, payload.data(), payload.size());
    return m;
}

}  // namespace

std::vector<std::uint8_t> name_payload(const std::string& name) {
    std::vector<std::uint8_t> p(wire::align8(name.size() + 1), 0);
    std::memcpy(p.data(), name.data(), name.size());
    return p;
}

RawClient::RawClient(std::uint16_t tcp_port) {
    fd_ = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
    const sockaddr_in a = loopback(tcp_port);
    if (::connect(fd_, reinterpret_cast<const sockaddr*>(&a), sizeof a) != 0)
        throw std::runtime_error("RawClient: connect failed");
    const int one = 1;
    ::setsockopt(fd_, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
}

RawClient::~RawClient() {
    ::close(fd_);
}

void RawClient::send_raw(const std::vector<std::uint8_t>& bytes) {
    std::size_t off = 0;
    while (off < bytes.size()) {
        const ssize_t n = ::send(fd_, bytes.data() + off, bytes.size() - off, MSG_NOSIGNAL);
        if (n <= 0) throw std::runtime_error("RawClient: send failed");
        off += std::size_t(n);
    }
}

void RawClient::send(std::uint16_t cmd, std::uint16_t data_type, std::uint32_t count, std::uint32_t p1,
                     std::uint32_t p2, const std::vector<std::uint8_t>& payload) {
    send_raw(encode(cmd, data_type, count, p1, p2, payload));
}

void RawClient::handshake(const std::string& host, const std::string& user) {
    send(wire::cmd::VERSION, 0, wire::kMinorVersion, 0, 0);
    send(wire::cmd::CLIENT_NAME, 0, 0, 0, 0, name_payload(user));
    send(wire::cmd::HOST_NAME, 0, 0, 0, 0, name_payload(host));
    const auto v = expect(wire::cmd::VERSION);
    if (v.h.count != wire::kMinorVersion) throw std::runtime_error("RawClient: server minor version not 13");
}

bool RawClient::fill(std::size_t n, std::chrono::milliseconds timeout) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    std::vector<std::uint8_t> chunk(1 << 20);
    while (buf_.size() < n) {
        const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
            deadline - std::chrono::steady_clock::now());
        if (left.count() <= 0) return false;
        pollfd p{fd_, POLLIN, 0};
        if (::poll(&p, 1, static_cast<int>(left.count())) <= 0) return false;
        const ssize_t got = ::recv(fd_, chunk.data(), chunk.size(), 0);
        if (got <= 0) throw std::runtime_error("RawClient: connection closed by the server");
        buf_.insert(buf_.end(), chunk.begin(), chunk.begin() + got);
    }
    return true;
}

std::optional<RawMessage> RawClient::recv(std::chrono::milliseconds timeout) {
    if (!fill(16, timeout)) return std::nullopt;
    if (wire::get16(buf_.data() + 2) == 0xFFFF && wire::get16(buf_.data() + 6) == 0 && !fill(24, timeout))
        return std::nullopt;
    auto p = wire::parse_frame(buf_, std::size_t(1) << 31);
    if (p.status == wire::Frame::Incomplete) {
        if (!fill(p.header.header_size() + p.header.payload_size, timeout)) return std::nullopt;
        p = wire::parse_frame(buf_, std::size_t(1) << 31);
    }
    if (p.status != wire::Frame::Ok) throw std::runtime_error("RawClient: malformed message from the server");
    RawMessage m;
    m.h = p.header;
    m.payload.assign(p.payload.begin(), p.payload.end());
    buf_.erase(buf_.begin(), buf_.begin() + static_cast<std::ptrdiff_t>(p.consumed));
    return m;
}

RawMessage RawClient::expect(std::uint16_t cmd, std::chrono::milliseconds timeout) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    for (;;) {
        const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
            deadline - std::chrono::steady_clock::now());
        auto m = recv(std::max(left, std::chrono::milliseconds(1)));
        if (!m) throw std::runtime_error("RawClient: no message " + std::to_string(cmd) + " in time");
        if (m->h.command == cmd) return *m;
    }
}

bool RawClient::closed_by_server(std::chrono::milliseconds timeout) {
    try {
        const auto deadline = std::chrono::steady_clock::now() + timeout;
        while (std::chrono::steady_clock::now() < deadline) recv(std::chrono::milliseconds(100));
    } catch (const std::runtime_error&) {
        return true;
    }
    return false;
}

RawClient::Created RawClient::create(const std::string& name, std::uint32_t cid) {
    send(wire::cmd::CREATE_CHAN, 0, 0, cid, wire::kMinorVersion, name_payload(name));
    auto m = recv();
    if (!m) throw std::runtime_error("RawClient: no reply to CREATE_CHAN " + name);
    if (m->h.command == wire::cmd::CREATE_CH_FAIL) return {};
    if (m->h.command != wire::cmd::ACCESS_RIGHTS || m->h.p1 != cid)
        throw std::runtime_error("RawClient: ACCESS_RIGHTS did not come first for " + name);
    Created c;
    c.rights = m->h.p2;
    auto r = recv();
    if (!r || r->h.command != wire::cmd::CREATE_CHAN || r->h.p1 != cid)
        throw std::runtime_error("RawClient: no CREATE_CHAN reply for " + name);
    c.sid = r->h.p2;
    c.type = r->h.data_type;
    c.count = r->h.count;
    return c;
}

std::vector<RawMessage> udp_search(std::uint16_t udp_port, const std::string& name, std::uint32_t search_id,
                                   std::chrono::milliseconds timeout) {
    const int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    auto d = encode(wire::cmd::VERSION, 1, wire::kMinorVersion, 77, 0, {});
    const auto s =
        encode(wire::cmd::SEARCH, 5, wire::kMinorVersion, search_id, search_id, name_payload(name));
    d.insert(d.end(), s.begin(), s.end());
    const sockaddr_in a = loopback(udp_port);
    ::sendto(fd, d.data(), d.size(), 0, reinterpret_cast<const sockaddr*>(&a), sizeof a);
    std::vector<RawMessage> out;
    pollfd p{fd, POLLIN, 0};
    if (::poll(&p, 1, static_cast<int>(timeout.count())) > 0) {
        std::vector<std::uint8_t> buf(65536);
        const ssize_t n = ::recv(fd, buf.data(), buf.size(), 0);
        std::size_t pos = 0;
        while (n > 0 && pos < std::size_t(n)) {
            const auto f = wire::parse_frame({buf.data() + pos, std::size_t(n) - pos}, 65536);
            if (f.status != wire::Frame::Ok) break;
            out.push_back({f.header, {f.payload.begin(), f.payload.end()}});
            pos += f.consumed;
        }
    }
    ::close(fd);
    return out;
}

}  // namespace alignd::test
