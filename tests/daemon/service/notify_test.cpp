#include <catch2/catch.hpp>

#include <poll.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cstring>
#include <random>

#include "daemon/service/notify.h"
#include "tests/support/subprocess.h"

using namespace alignd::daemon;

namespace {

// The service manager's end: a datagram socket bound to a path or an abstract name.
class Listener {
public:
    explicit Listener(const std::string& name) {
        fd_ = ::socket(AF_UNIX, SOCK_DGRAM, 0);
        sockaddr_un a{};
        a.sun_family = AF_UNIX;
        std::memcpy(a.sun_path, name.data(), name.size());
        socklen_t len = static_cast<socklen_t>(offsetof(sockaddr_un, sun_path) + name.size());
        if (name[0] == '@')
            a.sun_path[0] = '\0';
        else
            len += 1;
        REQUIRE(::bind(fd_, reinterpret_cast<sockaddr*>(&a), len) == 0);
    }
    ~Listener() { ::close(fd_); }
    std::string receive() {
        pollfd p{fd_, POLLIN, 0};
        if (::poll(&p, 1, 5000) != 1) return "<timeout>";
        char buf[4096];
        const ssize_t n = ::recv(fd_, buf, sizeof buf, 0);
        return n < 0 ? "<error>" : std::string(buf, static_cast<std::size_t>(n));
    }

private:
    int fd_ = -1;
};

}  // namespace

TEST_CASE("sd_notify datagrams reach a socket bound to a path") {
    const std::string path = alignd::test::scratch_dir("notify") + "/notify.sock";
    Listener listener(path);
    Notifier n(path, std::chrono::seconds(20));
    REQUIRE(n.active());
    CHECK(n.ready("Idle, 0 evaluations"));
    CHECK(listener.receive() == "READY=1\nSTATUS=Idle, 0 evaluations");
    CHECK(n.status("Optimizing, 12 evaluations"));
    CHECK(listener.receive() == "STATUS=Optimizing, 12 evaluations");
    CHECK(n.watchdog());
    CHECK(listener.receive() == "WATCHDOG=1");
    CHECK(n.stopping("Stopping"));
    CHECK(listener.receive() == "STOPPING=1\nSTATUS=Stopping");
    REQUIRE(n.watchdog_interval());
    CHECK(n.watchdog_interval()->count() == 10'000'000);
}

TEST_CASE("sd_notify datagrams reach an abstract socket named with a leading @") {
    const std::string name =
        "@alignd-test-" + std::to_string(::getpid()) + "-" + std::to_string(std::random_device{}());
    Listener listener(name);
    Notifier n(name);
    CHECK(n.ready("Idle"));
    CHECK(listener.receive() == "READY=1\nSTATUS=Idle");
    CHECK_FALSE(n.watchdog_interval());
}

TEST_CASE("Without NOTIFY_SOCKET the notifier is inactive and sends nothing") {
    Notifier n("");
    CHECK_FALSE(n.active());
    CHECK_FALSE(n.ready("Idle"));
    Notifier relative("relative/path");
    CHECK_FALSE(relative.active());
}
