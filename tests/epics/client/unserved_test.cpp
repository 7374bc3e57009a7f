// What the client does when nobody serves the PV: no server runs in these tests.
#include <catch2/catch.hpp>

#include <chrono>
#include <thread>

#include "epics/client.h"
#include "tests/support/net.h"

using namespace alignd::epics;

namespace {
// A search address where certainly nobody answers: a free loopback port.
Config nobody() {
    return Config::from_env()
        .with_addr_list("127.0.0.1:" + std::to_string(alignd::test::free_port()))
        .with_auto_addr_list(false)
        .with_connect_timeout(0.3)
        .with_io_timeout(0.3);
}
}  // namespace

TEST_CASE("A PV nobody serves stays disconnected and waiting for it times out naming the PV") {
    Context ctx(nobody());
    Channel ch(ctx, "NOBODY:serves.this");
    CHECK_FALSE(ch.connected());
    CHECK(ch.native_type() == FieldType::Unknown);
    CHECK(ch.element_count() == 0);
    CHECK_FALSE(ch.read_access());
    CHECK_FALSE(ch.write_access());
    CHECK(ch.host().empty());
    try {
        ch.wait_connected();
        FAIL("wait_connected returned for a PV nobody serves");
    } catch (const CaError& e) {
        CHECK(e.timed_out());
        CHECK(e.pv() == "NOBODY:serves.this");
        CHECK_THAT(e.what(), Catch::Contains("NOBODY:serves.this") && Catch::Contains("timeout"));
    }
}

TEST_CASE("get, control and put on a disconnected channel fail with CaError") {
    Context ctx(nobody());
    Channel ch(ctx, "NOBODY:pv");
    CHECK_THROWS_AS(ch.get<double>(0.1), CaError);
    CHECK_THROWS_AS(ch.get<std::vector<std::uint16_t>>(0.1), CaError);
    CHECK_THROWS_AS(ch.control(0.1), CaError);
    CHECK_THROWS_AS(ch.put(1.0), CaError);
    CHECK_THROWS_AS(ch.put_callback(std::string("x")), CaError);
    try {
        ch.put_wait(2.0, 0.1);
        FAIL("put_wait on a disconnected channel returned");
    } catch (const CaError& e) {
        CHECK(e.pv() == "NOBODY:pv");
    }
}

TEST_CASE("A subscription on a PV nobody serves is created and destroyed cleanly") {
    Context ctx(nobody());
    Channel ch(ctx, "NOBODY:monitored");
    int calls = 0;
    {
        Subscription s = ch.subscribe<double>([&](const Timed<double>&) { ++calls; });
        CHECK(static_cast<bool>(s));
        std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    CHECK(calls == 0);
}

TEST_CASE("Channels may outlive their Context object and be used from other threads") {
    std::optional<Channel> ch;
    {
        Context ctx(nobody());
        ch.emplace(ctx, "NOBODY:late");
    }
    std::thread t([&] { CHECK_THROWS_AS(ch->wait_connected(0.05), CaError); });
    t.join();
    ch.reset();
    Context again(nobody());  // a fresh context after the old one went away with its last channel
    CHECK(again.native() != nullptr);
}
