#include <catch2/catch.hpp>

#include <cstdlib>
#include <string>

#include "epics/client.h"

using alignd::epics::Config;
using alignd::epics::Context;

TEST_CASE("Config is read from the EPICS environment and overridable in code") {
    setenv("EPICS_CA_ADDR_LIST", "127.0.0.1:15064 10.0.0.255", 1);
    setenv("EPICS_CA_AUTO_ADDR_LIST", "NO", 1);
    setenv("EPICS_CA_MAX_ARRAY_BYTES", "1000000", 1);
    setenv("ALIGND_CA_IO_TIMEOUT", "0.25", 1);
    Config c = Config::from_env();
    REQUIRE(c.addr_list);
    CHECK(*c.addr_list == "127.0.0.1:15064 10.0.0.255");
    REQUIRE(c.auto_addr_list);
    CHECK_FALSE(*c.auto_addr_list);
    CHECK(c.max_array_bytes == 1000000);
    CHECK(c.io_timeout == Approx(0.25));

    c.with_addr_list("127.0.0.1:5")
        .with_auto_addr_list(true)
        .with_io_timeout(2)
        .with_max_array_bytes(1 << 26);
    CHECK(*c.addr_list == "127.0.0.1:5");
    CHECK(*c.auto_addr_list);
    CHECK(c.io_timeout == 2.0);
    CHECK(c.max_array_bytes == std::size_t{1} << 26);
    unsetenv("ALIGND_CA_IO_TIMEOUT");
}

TEST_CASE("Without EPICS_CA_MAX_ARRAY_BYTES the context allows camera-sized arrays") {
    unsetenv("EPICS_CA_MAX_ARRAY_BYTES");
    const Config c = Config::from_env();
    CHECK(c.max_array_bytes >= std::size_t{4096} * 4096 * 2 * 2);  // a 4096x4096 uint16 frame, twice
    Context ctx(c);
    // libca reads the variable when the context is created: it must be in the environment by then.
    const char* v = std::getenv("EPICS_CA_MAX_ARRAY_BYTES");
    REQUIRE(v != nullptr);
    CHECK(std::stoull(v) == c.max_array_bytes);
}

TEST_CASE("A caller's EPICS_CA_MAX_ARRAY_BYTES is kept") {
    setenv("EPICS_CA_MAX_ARRAY_BYTES", "200000000", 1);
    Context ctx;
    CHECK(std::string(std::getenv("EPICS_CA_MAX_ARRAY_BYTES")) == "200000000");
    CHECK(ctx.config().max_array_bytes == 200000000u);
}

TEST_CASE("A malformed number in the environment is an error naming the variable") {
    setenv("EPICS_CA_MAX_ARRAY_BYTES", "lots", 1);
    CHECK_THROWS_WITH(Config::from_env(), Catch::Contains("EPICS_CA_MAX_ARRAY_BYTES"));
    unsetenv("EPICS_CA_MAX_ARRAY_BYTES");
    setenv("ALIGND_CA_CONNECT_TIMEOUT", "-1", 1);
    CHECK_THROWS_WITH(Config::from_env(), Catch::Contains("ALIGND_CA_CONNECT_TIMEOUT"));
    unsetenv("ALIGND_CA_CONNECT_TIMEOUT");
}
