// A CA server of the project's own on a free loopback port, and a client context that finds it.
#pragma once

#include <memory>
#include <string>

#include "epics/client.h"
#include "epics/server.h"
#include "tests/support/net.h"

namespace alignd::test {

inline epics::ServerConfig loopback_server_config(std::uint16_t port) {
    return epics::ServerConfig::from_env()
        .port(port)
        .interface("127.0.0.1")
        .beacon_period(std::chrono::milliseconds(200))
        .beacon_addresses({"127.0.0.1:" + std::to_string(free_port())});
}

inline epics::Config loopback_client_config(std::uint16_t port) {
    return epics::Config::from_env()
        .with_addr_list("127.0.0.1:" + std::to_string(port))
        .with_auto_addr_list(false)
        .with_connect_timeout(5)
        .with_io_timeout(5);
}

struct Loopback {
    std::uint16_t port = free_port();
    std::unique_ptr<epics::Server> server = std::make_unique<epics::Server>(loopback_server_config(port));
    epics::Context ctx{loopback_client_config(port)};

    // Stops serving (clients see their channels drop) and serves again on the same port.
    void restart_server() { server.reset(); }
    void start_server() { server = std::make_unique<epics::Server>(loopback_server_config(port)); }
};

}  // namespace alignd::test
