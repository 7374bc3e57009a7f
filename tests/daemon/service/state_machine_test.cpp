#include <catch2/catch.hpp>

#include <set>

#include "daemon/service/state_machine.h"

using namespace alignd::daemon;

TEST_CASE("Every state of a run can reach Stopped through Stop, and Stopped accepts Start") {
    for (State s :
         {State::Connecting, State::Sampling, State::Optimizing, State::MovingToBest, State::Fault}) {
        const auto next = next_state(s, Trigger::Stop);
        REQUIRE(next);
        CHECK(*next == State::Stopping);
        CHECK(running(s));
    }
    CHECK(next_state(State::Stopping, Trigger::Halted) == State::Stopped);
    for (State s : {State::Idle, State::Converged, State::Stopped}) {
        CHECK(next_state(s, Trigger::Start) == State::Connecting);
        CHECK_FALSE(running(s));
    }
}

TEST_CASE("Start during a run is refused by the table") {
    for (State s : {State::Connecting, State::Sampling, State::Optimizing, State::MovingToBest,
                    State::Stopping, State::Fault})
        CHECK_FALSE(next_state(s, Trigger::Start));
}

TEST_CASE("The transition table is deterministic: one row per state and trigger") {
    std::set<std::pair<int, int>> seen;
    for (const auto& t : transitions)
        CHECK(seen.insert({static_cast<int>(t.from), static_cast<int>(t.trigger)}).second);
    CHECK(state_names().size() == state_count);
    CHECK(state_names()[4] == "MovingToBest");
}

TEST_CASE("A transition runs exit, observer, then entry, and refuses rows the table lacks") {
    std::vector<std::string> log;
    StateMachine sm([&](State from, Trigger t, State to, const std::string& why) {
        log.push_back(std::string(name(from)) + "-" + std::string(name(t)) + "->" + std::string(name(to)) +
                      ":" + why);
    });
    sm.on_exit(State::Idle, [&] { log.push_back("exit Idle"); });
    sm.on_entry(State::Connecting, [&] { log.push_back("enter Connecting"); });
    sm.fire(Trigger::Start, "operator");
    CHECK(sm.state() == State::Connecting);
    CHECK(log ==
          std::vector<std::string>{"exit Idle", "Idle-Start->Connecting:operator", "enter Connecting"});
    CHECK_THROWS_AS(sm.fire(Trigger::Start), RefusedTransition);
    CHECK_FALSE(sm.try_fire(Trigger::Arrived));
    CHECK(sm.state() == State::Connecting);
}

TEST_CASE("The fault timeout ends a run only from Fault, through Stopping (motors STOPped) to Stopped") {
    CHECK(next_state(State::Fault, Trigger::FaultTimeout) == State::Stopping);
    for (State s : {State::Idle, State::Connecting, State::Sampling, State::Optimizing, State::MovingToBest,
                    State::Converged, State::Stopping, State::Stopped})
        CHECK_FALSE(next_state(s, Trigger::FaultTimeout));
    std::vector<std::string> log;
    StateMachine sm([&](State, Trigger, State to, const std::string& why) {
        log.push_back(std::string(name(to)) + ":" + why);
    });
    int stops = 0;
    sm.on_entry(State::Stopping, [&] { ++stops; });
    sm.fire(Trigger::Start);
    sm.fire(Trigger::Disconnected, "TWIN:m1.RBV disconnected");
    sm.fire(Trigger::FaultTimeout, "TWIN:m1.RBV still disconnected after 2 s");
    sm.fire(Trigger::Halted, "every motor stopped");
    CHECK(sm.state() == State::Stopped);
    CHECK(stops == 1);
    CHECK(log.at(2) == "Stopping:TWIN:m1.RBV still disconnected after 2 s");
    CHECK(name(Trigger::FaultTimeout) == "FaultTimeout");
}
