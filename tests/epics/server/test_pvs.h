// Test support: a CA server on a free loopback port serving one PV of every native type, arrays,
// a camera-sized image and PVs with access rules, shared by the server's tests.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <string>

#include "epics/server.h"

namespace alignd::test {

struct TestPVs {
    static constexpr std::size_t kImageElements = 2048 * 1024;  // uint16: 4 MiB

    explicit TestPVs(epics::ServerConfig cfg = epics::ServerConfig());
    ~TestPVs();

    std::unique_ptr<epics::Server> server;
    std::map<std::string, epics::SharedPV> pvs;
    // PV name -> the last host that wrote it, for the host-list tests.
    std::uint16_t port() const { return server->udp_port(); }
    // Environment for a client of this server (loopback only, no auto address list).
    std::map<std::string, std::string> client_env() const;

    epics::SharedPV& operator[](const std::string& name) { return pvs.at(name); }

    struct Late;
    std::shared_ptr<Late> late;  // completes put-callbacks of T:SLOW after a delay
};

}  // namespace alignd::test
