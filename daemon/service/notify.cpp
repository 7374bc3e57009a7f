#include "daemon/service/notify.h"

#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cstdlib>
#include <cstring>

namespace alignd::daemon {

Notifier Notifier::from_env() {
    const char* sock = std::getenv("NOTIFY_SOCKET");
    std::optional<std::chrono::microseconds> wd;
    if (const char* usec = std::getenv("WATCHDOG_USEC"); usec && *usec) {
        // WATCHDOG_PID, when set, names the process meant; another process ignores the watchdog.
        const char* pid = std::getenv("WATCHDOG_PID");
        if (!pid || !*pid || std::strtol(pid, nullptr, 10) == ::getpid())
            wd = std::chrono::microseconds(std::strtoll(usec, nullptr, 10));
    }
    return Notifier(sock ? sock : "", wd);
}

Notifier::Notifier(std::string socket_path, std::optional<std::chrono::microseconds> watchdog)
    : path_(std::move(socket_path)), watchdog_(watchdog) {
    if (path_.empty() || (path_[0] != '/' && path_[0] != '@')) return;
    if (path_.size() >= sizeof(sockaddr_un::sun_path)) return;
    fd_ = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
}

Notifier::~Notifier() {
    if (fd_ >= 0) ::close(fd_);
}

Notifier::Notifier(Notifier&& other) noexcept
    : fd_(other.fd_), path_(std::move(other.path_)), watchdog_(other.watchdog_) {
    other.fd_ = -1;
}

bool Notifier::send(const std::string& assignments) {
    if (fd_ < 0) return false;
    sockaddr_un addr{};
    addr.sun_family = AF_UNIX;
    std::memcpy(addr.sun_path, path_.data(), path_.size());
    socklen_t len = static_cast<socklen_t>(offsetof(sockaddr_un, sun_path) + path_.size());
    if (path_[0] == '@') {
        addr.sun_path[0] = '\0';  // abstract namespace: leading NUL, length without terminator
    } else {
        len += 1;
    }
    const ssize_t n = ::sendto(fd_, assignments.data(), assignments.size(), MSG_NOSIGNAL,
                               reinterpret_cast<const sockaddr*>(&addr), len);
    return n == static_cast<ssize_t>(assignments.size());
}

std::optional<std::chrono::microseconds> Notifier::watchdog_interval() const {
    if (!watchdog_ || watchdog_->count() <= 0) return std::nullopt;
    return *watchdog_ / 2;
}

}  // namespace alignd::daemon
