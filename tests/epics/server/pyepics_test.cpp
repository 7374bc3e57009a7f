// pyepics (Debian's python3-pyepics, its own use of libca) as an independent client of the
// server: the scripts under tests/epics/pyepics/ exit 0 only when every check passed.
#include <catch2/catch.hpp>

#include <unistd.h>

#include <chrono>

#include "tests/epics/server/test_pvs.h"
#include "tests/support/subprocess.h"

using namespace alignd;

namespace {

int run_script(test::TestPVs& pvs, const std::string& script, std::string& log) {
    const std::string dir = test::scratch_dir("pyepics-" + script);
    test::Subprocess py({"/usr/bin/python3", test::source("tests/epics/pyepics/" + script)}, pvs.client_env(),
                        dir + "/log.txt");
    const int status = py.wait(std::chrono::seconds(120));
    log = py.log();
    return status;
}

std::string this_host() {
    char buf[256] = {};
    ::gethostname(buf, sizeof buf - 1);
    return buf;
}

}  // namespace

// Hidden from discovery: tests/epics/tests.cmake declares these as their own CTest entries.
TEST_CASE("pyepics reads every native type and DBR form and a 4 MiB array from the server",
          "[.pyepics-caget]") {
    test::TestPVs pvs;
    std::string log;
    const int status = run_script(pvs, "caget_types.py", log);
    INFO(log);
    CHECK(status == 0);
    CHECK(log.find("PASS") != std::string::npos);
}

TEST_CASE("pyepics writes with and without completion and monitors and is refused where access denies it",
          "[.pyepics-caput]") {
    test::TestPVs pvs;
    epics::Access here;
    here.write_hosts = {this_host()};
    epics::SharedPV writable(epics::NativeType::Double, 1, 0.0, {}, here);
    pvs.server->add("T:WRITABLE_HERE", writable);
    std::string log;
    const int status = run_script(pvs, "caput_monitor.py", log);
    INFO(log);
    CHECK(status == 0);
    CHECK(log.find("PASS") != std::string::npos);
    CHECK(pvs["T:RO"].value().as_double() == 1.0);
    CHECK(pvs["T:HOSTONLY"].value().as_double() == 2.0);
    CHECK(writable.value().as_double() == 6.0);
}
