#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "tests/support/subprocess.h"

using namespace std::chrono_literals;

namespace {

std::string read(const std::string& path) {
    std::ifstream in(path);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

}  // namespace

TEST_CASE("alignd@.service declares notify, watchdog, restart, a dedicated user and the hardening") {
    const std::string unit = read(alignd::test::source("systemd/alignd@.service"));
    for (const char* line :
         {"Type=notify", "WatchdogSec=", "Restart=on-failure", "User=alignd", "NoNewPrivileges=yes",
          "ProtectSystem=strict", "PrivateTmp=yes", "StateDirectory=alignd/%i",
          "EnvironmentFile=-/etc/alignd/ca.env", "ExecStart=/usr/bin/alignd run --config /etc/alignd/%i.yaml",
          "ExecReload=/bin/kill -HUP $MAINPID"})
        CHECK_THAT(unit, Catch::Contains(line));
}

TEST_CASE("systemd-analyze verify accepts alignd@.service") {
    // The unit names the installed binary; point it at the built one so that verify can check
    // that the command exists. Everything else is verified as shipped.
    std::string unit = read(alignd::test::source("systemd/alignd@.service"));
    const std::string installed = "/usr/bin/alignd";
    const auto at = unit.find(installed);
    REQUIRE(at != std::string::npos);
    unit.replace(at, installed.size(), alignd::test::binary("daemon/alignd"));
    const auto dir = alignd::test::scratch_dir("systemd");
    const std::string copy = dir + "/alignd@kb.service";
    std::ofstream(copy) << unit;
    alignd::test::Subprocess verify({"/usr/bin/systemd-analyze", "verify", "--man=no", copy}, {},
                                    dir + "/verify.log");
    const int rc = verify.wait(60s);
    INFO(verify.log());
    CHECK(rc == 0);
    CHECK(verify.log().empty());
}
