#include <catch2/catch.hpp>

#include <unistd.h>

#include "daemon/service/control_pvs.h"
#include "epics/client.h"
#include "epics/server.h"
#include "tests/support/net.h"

using namespace alignd::daemon;
using namespace std::chrono_literals;

namespace {

std::string this_host() {
    char name[256] = {};
    ::gethostname(name, sizeof name - 1);
    return name;
}

struct Served {
    explicit Served(std::vector<std::string> hosts)
        : port(alignd::test::free_port()),
          server(alignd::epics::ServerConfig().port(port).interface("127.0.0.1").beacon_addresses({})),
          pvs(server, "T:ALIGN:", hosts, commands, 100),
          ctx(alignd::epics::Config()
                  .with_addr_list("127.0.0.1:" + std::to_string(port))
                  .with_auto_addr_list(false)) {}
    std::uint16_t port;
    CommandQueue commands;
    alignd::epics::Server server;
    ControlPvs pvs;
    alignd::epics::Context ctx;
};

}  // namespace

TEST_CASE("A write of 1 to Start from an allowed host becomes a Start command naming the host") {
    Served s({this_host()});
    alignd::epics::Channel start(s.ctx, "T:ALIGN:Start");
    start.wait_connected(5.0);
    CHECK(start.write_access());
    start.put_wait(std::int32_t{1}, 5.0);
    const auto c = s.commands.pop(2000ms);
    REQUIRE(c);
    CHECK(c->kind == Command::Kind::Start);
    CHECK_THAT(c->origin, Catch::Contains(this_host()));
}

TEST_CASE("A write to Start from a host that is not allowed is refused and starts nothing") {
    Served s({"control-room-7"});
    alignd::epics::Channel start(s.ctx, "T:ALIGN:Start");
    start.wait_connected(5.0);
    CHECK_FALSE(start.write_access());
    CHECK_THROWS(start.put_wait(std::int32_t{1}, 2.0));
    CHECK_FALSE(s.commands.pop(300ms));
}

TEST_CASE("Status PVs show state names, the message and the fitness history") {
    Served s({this_host()});
    s.pvs.ensure_layout({"T:ALIGN:", {"kbv_pitch"}, {"mrad"}, {"flux"}, 0});
    s.pvs.post_state(State::Optimizing);
    s.pvs.post_message("initial samples done (16); Bayesian optimization");
    s.pvs.post_sample(1.5, 1.5, {"kbv_pitch"}, {0.01}, {0.01}, {{"flux", 1e5}});
    s.pvs.post_sample(NAN, 1.5, {"kbv_pitch"}, {0.02}, {0.01}, {{"flux", 10}});
    alignd::epics::Channel state(s.ctx, "T:ALIGN:State"), hist(s.ctx, "T:ALIGN:FitnessHistory"),
        best(s.ctx, "T:ALIGN:kbv_pitch:Best"), flux(s.ctx, "T:ALIGN:flux:Last"),
        msg(s.ctx, "T:ALIGN:Message");
    for (auto* c : {&state, &hist, &best, &flux, &msg}) c->wait_connected(5.0);
    CHECK(state.get<alignd::epics::EnumValue>().text == "Optimizing");
    CHECK(state.control().enum_strings.size() == 9);
    const auto h = hist.get<std::vector<double>>();
    REQUIRE(h.size() == 2);
    CHECK(h[0] == 1.5);
    CHECK(std::isnan(h[1]));
    CHECK(best.get<double>() == 0.01);
    CHECK(flux.get<double>() == 10);
    CHECK(msg.get<std::string>() ==
          std::string("initial samples done (16); Bayesian optimization").substr(0, 39));
    for (const auto& n : s.pvs.names()) CHECK(n.rfind("T:ALIGN:", 0) == 0);
}
