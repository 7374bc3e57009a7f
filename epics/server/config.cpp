// ServerConfig::from_env: the EPICS_CAS_* variables rsrv reads (facts C.6).
#include <cstdlib>
#include <sstream>
#include <string>

#include "epics/server.h"

namespace alignd::epics {
namespace {

const char* env(const char* name) {
    const char* v = std::getenv(name);
    return (v && *v) ? v : nullptr;
}

}  // namespace

ServerConfig ServerConfig::from_env() {
    ServerConfig c;
    const char* port = env("EPICS_CAS_SERVER_PORT");
    if (!port) port = env("EPICS_CA_SERVER_PORT");
    if (port) {
        const long p = std::strtol(port, nullptr, 10);
        if (p > 0 && p < 65536) c.port(static_cast<std::uint16_t>(p));
    }
    if (const char* intf = env("EPICS_CAS_INTF_ADDR_LIST")) {
        std::istringstream in(intf);
        std::string first;
        if (in >> first) c.interface(first);
    }
    const char* period = env("EPICS_CAS_BEACON_PERIOD");
    if (!period) period = env("EPICS_CA_BEACON_PERIOD");
    if (period) {
        const double s = std::strtod(period, nullptr);
        if (s > 0) c.beacon_period(std::chrono::milliseconds(static_cast<long>(s * 1000)));
    }
    std::string repeater = "5065";
    if (const char* r = env("EPICS_CAS_BEACON_PORT"))
        repeater = r;
    else if (const char* r2 = env("EPICS_CA_REPEATER_PORT"))
        repeater = r2;
    std::vector<std::string> beacons;
    if (const char* list = env("EPICS_CAS_BEACON_ADDR_LIST")) {
        std::istringstream in(list);
        for (std::string a; in >> a;)
            beacons.push_back(a.find(':') == std::string::npos ? a + ":" + repeater : a);
    }
    if (beacons.empty()) beacons.push_back("127.0.0.1:" + repeater);
    c.beacon_addresses(std::move(beacons));
    return c;
}

}  // namespace alignd::epics
