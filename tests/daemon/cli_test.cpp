#include <catch2/catch.hpp>

#include <chrono>

#include "tests/support/subprocess.h"

using namespace std::chrono_literals;

TEST_CASE("alignd version exits 0 and an unknown command exits 2") {
    alignd::test::Subprocess ok({alignd::test::binary("daemon/alignd"), "version"}, {},
                                alignd::test::scratch_dir("cli") + "/out.log");
    CHECK(ok.wait(10s) == 0);
    CHECK_THAT(ok.log(), Catch::Contains("Channel Access 4.13"));
    alignd::test::Subprocess bad({alignd::test::binary("daemon/alignd"), "no-such-command"}, {},
                                 alignd::test::scratch_dir("cli") + "/out.log");
    CHECK(bad.wait(10s) == 2);
    CHECK_THAT(bad.log(), Catch::Contains("unknown command 'no-such-command'"));
}
