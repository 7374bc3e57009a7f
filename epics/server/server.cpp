// Server: sockets and the single I/O thread (epoll) that moves bytes between them and circuits.
#include <arpa/inet.h>
#include <fcntl.h>
#include <netdb.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <sys/epoll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <spdlog/spdlog.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <thread>
#include <unordered_map>

#include "epics/server.h"
#include "epics/server/circuit.h"
#include "epics/server/search_rescue.h"
#include "epics/server/udp.h"

namespace alignd::epics {

using Clock = std::chrono::steady_clock;

namespace {

// A file descriptor owned by one object.
class Fd {
public:
    Fd() = default;
    explicit Fd(int fd) : fd_(fd) {}
    ~Fd() { reset(); }
    Fd(Fd&& o) noexcept : fd_(o.fd_) { o.fd_ = -1; }
    Fd& operator=(Fd&& o) noexcept {
        if (this != &o) {
            reset();
            fd_ = o.fd_;
            o.fd_ = -1;
        }
        return *this;
    }
    int get() const { return fd_; }
    void reset() {
        if (fd_ >= 0) ::close(fd_);
        fd_ = -1;
    }

private:
    int fd_ = -1;
};

std::string errno_text() {
    return std::strerror(errno);
}

sockaddr_in make_addr(const std::string& host, std::uint16_t port) {
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(port);
    if (::inet_pton(AF_INET, host.c_str(), &a.sin_addr) != 1) {
        addrinfo hints{};
        hints.ai_family = AF_INET;
        addrinfo* res = nullptr;
        if (::getaddrinfo(host.c_str(), nullptr, &hints, &res) != 0 || !res)
            throw ServerError("CA server: cannot resolve address \"" + host + "\"");
        a.sin_addr = reinterpret_cast<sockaddr_in*>(res->ai_addr)->sin_addr;
        ::freeaddrinfo(res);
    }
    return a;
}

std::uint16_t bound_port(int fd) {
    sockaddr_in a{};
    socklen_t len = sizeof a;
    ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len);
    return ntohs(a.sin_port);
}

Fd open_socket(int type) {
    Fd fd(::socket(AF_INET, type | SOCK_NONBLOCK | SOCK_CLOEXEC, 0));
    if (fd.get() < 0) throw ServerError("CA server: socket() failed: " + errno_text());
    const int one = 1;
    ::setsockopt(fd.get(), SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
    return fd;
}

bool try_bind(int fd, const std::string& host, std::uint16_t port) {
    const sockaddr_in a = make_addr(host, port);
    return ::bind(fd, reinterpret_cast<const sockaddr*>(&a), sizeof a) == 0;
}

}  // namespace

struct Server::Impl {
    ServerConfig cfg;
    server::Registry registry;
    std::shared_ptr<server::Notifier> notifier = std::make_shared<server::Notifier>();
    Fd udp, tcp, ep;
    std::uint16_t udp_port = 0, tcp_port = 0;
    std::vector<sockaddr_in> beacon_to;
    std::atomic<bool> stopping{false};
    std::thread thread;

    server::SearchRescue rescue;  // I/O thread only

    struct Conn {
        Fd fd;
        std::uint32_t peer_ip = 0;  // network order
        std::shared_ptr<server::Circuit> circuit;
        Clock::time_point last_progress;
        bool want_out = false;
    };
    std::unordered_map<int, Conn> conns;  // I/O thread only

    std::atomic<std::size_t> n_circuits{0}, n_channels{0}, n_subs{0};
    std::atomic<std::uint64_t> n_dropped{0};

    explicit Impl(ServerConfig c) : cfg(std::move(c)) {
        udp = open_socket(SOCK_DGRAM);
        tcp = open_socket(SOCK_STREAM);
        const std::string& host = cfg.interface();
        if (cfg.port() != 0) {
            if (!try_bind(udp.get(), host, cfg.port()))
                throw ServerError("CA server: cannot bind UDP " + host + ":" + std::to_string(cfg.port()) +
                                  ": " + errno_text());
            // Like rsrv: when the TCP port is taken (another server), take any; the search reply
            // tells clients the real one.
            if (!try_bind(tcp.get(), host, cfg.port()) && !try_bind(tcp.get(), host, 0))
                throw ServerError("CA server: cannot bind TCP on " + host + ": " + errno_text());
        } else {
            bool ok = false;
            for (int attempt = 0; attempt < 50 && !ok; ++attempt) {
                tcp = open_socket(SOCK_STREAM);
                if (!try_bind(tcp.get(), host, 0))
                    throw ServerError("CA server: cannot bind TCP on " + host + ": " + errno_text());
                ok = try_bind(udp.get(), host, bound_port(tcp.get()));
            }
            if (!ok) throw ServerError("CA server: no port free for both UDP and TCP on " + host);
        }
        if (::listen(tcp.get(), 64) != 0) throw ServerError("CA server: listen() failed: " + errno_text());
        udp_port = bound_port(udp.get());
        tcp_port = bound_port(tcp.get());
        for (const auto& b : cfg.beacon_addresses()) {
            const auto colon = b.rfind(':');
            const std::string h = colon == std::string::npos ? b : b.substr(0, colon);
            const long p =
                colon == std::string::npos ? 5065 : std::strtol(b.c_str() + colon + 1, nullptr, 10);
            beacon_to.push_back(make_addr(h, static_cast<std::uint16_t>(p)));
        }
        ep = Fd(::epoll_create1(EPOLL_CLOEXEC));
        if (ep.get() < 0) throw ServerError("CA server: epoll_create1 failed: " + errno_text());
        watch(udp.get(), EPOLLIN);
        watch(tcp.get(), EPOLLIN);
        watch(notifier->fd(), EPOLLIN);
        thread = std::thread([this] { run(); });
    }

    ~Impl() {
        stopping = true;
        notifier->push([] {});
        thread.join();
        conns.clear();
    }

    void watch(int fd, std::uint32_t events, int op = EPOLL_CTL_ADD) {
        epoll_event e{};
        e.events = events;
        e.data.fd = fd;
        ::epoll_ctl(ep.get(), op, fd, &e);
    }

    void run() {
        auto beacon_interval = std::chrono::milliseconds(20);
        auto next_beacon = Clock::now();
        std::uint32_t beacon_counter = 0;
        std::vector<std::uint8_t> dgram(64 * 1024);
        epoll_event events[64];
        while (!stopping) {
            const auto now = Clock::now();
            if (now >= next_beacon) {
                send_beacon(beacon_counter++);
                beacon_interval = std::min(beacon_interval * 2, cfg.beacon_period());
                next_beacon = now + beacon_interval;
            }
            auto wake = next_beacon;
            if (const auto r = rescue.next_due()) wake = std::min(wake, *r);
            const auto wait = std::chrono::duration_cast<std::chrono::milliseconds>(wake - now).count();
            const int n =
                ::epoll_wait(ep.get(), events, 64, static_cast<int>(std::clamp<long>(wait, 1, 500)));
            for (int i = 0; i < n && !stopping; ++i) {
                const int fd = events[i].data.fd;
                if (fd == notifier->fd()) {
                    notifier->drain();
                } else if (fd == udp.get()) {
                    serve_udp(dgram);
                } else if (fd == tcp.get()) {
                    accept_all();
                } else {
                    auto it = conns.find(fd);
                    if (it == conns.end()) continue;
                    if (events[i].events & (EPOLLIN | EPOLLHUP | EPOLLERR)) receive(it->second);
                }
            }
            send_rescues();
            flush_all();
        }
    }

    void send_beacon(std::uint32_t counter) {
        const auto b = server::beacon(tcp_port, counter);
        for (const auto& to : beacon_to)
            ::sendto(udp.get(), b.data(), b.size(), MSG_DONTWAIT, reinterpret_cast<const sockaddr*>(&to),
                     sizeof to);
    }

    void serve_udp(std::vector<std::uint8_t>& buf) {
        for (int k = 0; k < 64; ++k) {
            sockaddr_in from{};
            socklen_t len = sizeof from;
            const ssize_t n = ::recvfrom(udp.get(), buf.data(), buf.size(), MSG_DONTWAIT,
                                         reinterpret_cast<sockaddr*>(&from), &len);
            if (n <= 0) return;
            const std::span<const std::uint8_t> request(buf.data(), std::size_t(n));
            if (answer(request, from) && cfg.rescue_searches()) rescue.answered(from, request, Clock::now());
        }
    }

    // Answers a search datagram; true when some name of it is served here.
    bool answer(std::span<const std::uint8_t> request, const sockaddr_in& to) {
        const auto replies = server::answer_search(request, registry, tcp_port);
        for (const auto& r : replies)
            ::sendto(udp.get(), r.data(), r.size(), MSG_DONTWAIT, reinterpret_cast<const sockaddr*>(&to),
                     sizeof to);
        return !replies.empty();
    }

    void send_rescues() {
        for (const auto& d : rescue.take_due(Clock::now())) answer(d.request, d.to);
    }

    void accept_all() {
        for (;;) {
            sockaddr_in from{};
            socklen_t len = sizeof from;
            Fd fd(
                ::accept4(tcp.get(), reinterpret_cast<sockaddr*>(&from), &len, SOCK_NONBLOCK | SOCK_CLOEXEC));
            if (fd.get() < 0) return;
            char ip[INET_ADDRSTRLEN] = {};
            ::inet_ntop(AF_INET, &from.sin_addr, ip, sizeof ip);
            const std::string peer = std::string(ip) + ":" + std::to_string(ntohs(from.sin_port));
            if (conns.size() >= cfg.max_clients()) {
                spdlog::warn("CA server: refusing client {}: {} circuits already", peer, conns.size());
                continue;
            }
            const int one = 1;
            ::setsockopt(fd.get(), IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
            server::CircuitLimits lim;
            lim.max_send_queue = cfg.max_send_queue_bytes();
            lim.max_message = cfg.max_message_bytes();
            lim.tcp_port = tcp_port;
            Conn c;
            c.peer_ip = from.sin_addr.s_addr;
            c.circuit = std::make_shared<server::Circuit>(notifier, registry, lim, peer);
            c.circuit->send_version();  // rsrv queues its VERSION on accept
            c.last_progress = Clock::now();
            const int raw = fd.get();
            c.fd = std::move(fd);
            watch(raw, EPOLLIN);
            conns.emplace(raw, std::move(c));
            n_circuits = conns.size();
        }
    }

    void close_conn(int fd, const std::string& why, bool dropped) {
        auto it = conns.find(fd);
        if (it == conns.end()) return;
        if (dropped) {
            spdlog::warn("CA server: dropping client {}: {}", it->second.circuit->peer(), why);
            ++n_dropped;
        }
        if (it->second.circuit->emptied() && cfg.rescue_searches())
            rescue.emptied_circuit_closed(it->second.peer_ip, it->second.circuit->emptied_at(), Clock::now());
        ::epoll_ctl(ep.get(), EPOLL_CTL_DEL, fd, nullptr);
        conns.erase(it);
        n_circuits = conns.size();
    }

    void receive(Conn& c) {
        const int fd = c.fd.get();
        // Bounded work per wake-up so that one busy client cannot starve the others.
        for (int k = 0; k < 16; ++k) {
            auto space = c.circuit->rx_space();
            const ssize_t n = ::recv(fd, space.data(), space.size(), MSG_DONTWAIT);
            if (n == 0) return close_conn(fd, "closed by client", false);  // libca waits for our close
            if (n < 0) {
                if (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR) return;
                return close_conn(fd, errno_text(), false);
            }
            if (!c.circuit->rx_commit(std::size_t(n))) {
                // Best effort: let the client see the error reply that explains the drop.
                for (auto chunk = c.circuit->tx_front(); !chunk.empty(); chunk = c.circuit->tx_front()) {
                    const ssize_t sent = ::send(fd, chunk.data(), chunk.size(), MSG_DONTWAIT | MSG_NOSIGNAL);
                    if (sent <= 0) break;
                    c.circuit->tx_consumed(std::size_t(sent));
                }
                return close_conn(fd, c.circuit->reason(), true);
            }
            if (std::size_t(n) < space.size()) return;
        }
    }

    void flush(Conn& c) {
        const int fd = c.fd.get();
        const auto now = Clock::now();
        for (;;) {
            const auto chunk = c.circuit->tx_front();
            if (chunk.empty()) break;
            const ssize_t n = ::send(fd, chunk.data(), chunk.size(), MSG_DONTWAIT | MSG_NOSIGNAL);
            if (n > 0) {
                c.circuit->tx_consumed(std::size_t(n));
                c.last_progress = now;
                continue;
            }
            if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR)) break;
            return close_conn(fd, errno_text(), false);
        }
        const bool pending = c.circuit->tx_pending();
        if (!pending) c.last_progress = now;
        if (pending != c.want_out) {
            c.want_out = pending;
            watch(fd, EPOLLIN | (pending ? EPOLLOUT : 0u), EPOLL_CTL_MOD);
        }
        if (!c.circuit->healthy()) return close_conn(fd, c.circuit->reason(), true);
        if (pending && now - c.last_progress > cfg.send_timeout())
            return close_conn(
                fd, "no progress sending for " + std::to_string(cfg.send_timeout().count()) + " ms", true);
    }

    void flush_all() {
        std::vector<int> fds;
        fds.reserve(conns.size());
        std::size_t channels = 0, subs = 0;
        for (auto& [fd, c] : conns) {
            fds.push_back(fd);
            channels += c.circuit->channel_count();
            subs += c.circuit->subscription_count();
        }
        n_channels = channels;
        n_subs = subs;
        for (int fd : fds)
            if (auto it = conns.find(fd); it != conns.end()) flush(it->second);
    }
};

Server::Server(ServerConfig config) : impl_(std::make_unique<Impl>(std::move(config))) {
    spdlog::info("CA server: serving on {} (UDP {}, TCP {})", impl_->cfg.interface(), impl_->udp_port,
                 impl_->tcp_port);
}

Server::~Server() = default;

void Server::add(std::string name, SharedPV pv) {
    if (name.empty()) throw ServerError("CA server: empty PV name");
    if (!impl_->registry.add(name, std::move(pv)))
        throw ServerError("CA server: PV " + name + " is already served");
}

void Server::remove(const std::string& name) {
    if (!impl_->registry.remove(name)) return;
    std::string canonical(server::canonical_name(name));
    Impl* impl = impl_.get();
    impl_->notifier->push([impl, canonical] {
        for (auto& [fd, c] : impl->conns) c.circuit->disconnect_pv(canonical);
    });
}

std::uint16_t Server::udp_port() const {
    return impl_->udp_port;
}
std::uint16_t Server::tcp_port() const {
    return impl_->tcp_port;
}
const ServerConfig& Server::config() const {
    return impl_->cfg;
}

ServerStats Server::stats() const {
    ServerStats s;
    s.circuits = impl_->n_circuits;
    s.channels = impl_->n_channels;
    s.subscriptions = impl_->n_subs;
    s.circuits_dropped = impl_->n_dropped;
    return s;
}

}  // namespace alignd::epics
