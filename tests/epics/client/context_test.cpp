#include <catch2/catch.hpp>

#include <thread>

#include "epics/client.h"

TEST_CASE("libca loads and reports protocol 4.13") {
    CHECK(alignd::epics::libca_version() == "4.13");
}

TEST_CASE("A CA context is created, attached from another thread, and destroyed") {
    {
        alignd::epics::Context ctx;
        REQUIRE(ctx.native() != nullptr);
        std::thread t([&] { ctx.attach(); });
        t.join();
    }
    alignd::epics::Context again;  // a second context after the first is gone
    CHECK(again.native() != nullptr);
}
