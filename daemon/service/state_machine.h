// The daemon's states and the one table of transitions between them. Entry and exit actions are
// installed by the owner (the Controller) state by state; see daemon/service/controller.cpp, where
// each state's actions sit next to a copy of this table's rows for that state.
#pragma once

#include <array>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/error.h"

namespace alignd::daemon {

// The order is the State PV's enum order; panels and clients rely on it.
enum class State {
    Idle,
    Connecting,
    Sampling,
    Optimizing,
    MovingToBest,
    Converged,
    Stopping,
    Stopped,
    Fault
};
inline constexpr int state_count = 9;

enum class Trigger {
    Start,         // operator wrote Start (refused unless Idle, Converged or Stopped)
    Connected,     // every PV connected and checked against its limits
    InitialDone,   // the initial (quasi-random) samples are measured
    Converge,      // a stop rule of the agent fired (budget, plateau, low acquisition, wall clock)
    Arrived,       // at the final position (best point or snapshot), readback-confirmed
    Stop,          // operator wrote Stop, SIGTERM, or the run failed (too many failed arrivals)
    Halted,        // every motor reported stopped (and returned, when configured)
    Disconnected,  // a PV the run needs lost its connection
    Reconnected,   // every PV is back: re-check in Connecting, then continue
    FaultTimeout,  // a PV stayed disconnected longer than the fault timeout: the run ends
};

std::string_view name(State s);
std::string_view name(Trigger t);
std::vector<std::string> state_names();  // in enum order, for the State PV's enum strings

struct Transition {
    State from;
    Trigger trigger;
    State to;
};

// The whole behaviour of the daemon, in one table.
// clang-format off
inline constexpr std::array<Transition, 21> transitions{{
    // from                 trigger                 to
    {State::Idle,           Trigger::Start,         State::Connecting},
    {State::Converged,      Trigger::Start,         State::Connecting},
    {State::Stopped,        Trigger::Start,         State::Connecting},
    {State::Connecting,     Trigger::Connected,     State::Sampling},
    {State::Connecting,     Trigger::Disconnected,  State::Fault},
    {State::Connecting,     Trigger::Stop,          State::Stopping},
    {State::Sampling,       Trigger::InitialDone,   State::Optimizing},
    {State::Sampling,       Trigger::Converge,      State::MovingToBest},
    {State::Sampling,       Trigger::Disconnected,  State::Fault},
    {State::Sampling,       Trigger::Stop,          State::Stopping},
    {State::Optimizing,     Trigger::Converge,      State::MovingToBest},
    {State::Optimizing,     Trigger::Disconnected,  State::Fault},
    {State::Optimizing,     Trigger::Stop,          State::Stopping},
    {State::MovingToBest,   Trigger::Arrived,       State::Converged},
    {State::MovingToBest,   Trigger::Disconnected,  State::Fault},
    {State::MovingToBest,   Trigger::Stop,          State::Stopping},
    {State::Fault,          Trigger::Reconnected,   State::Connecting},
    {State::Fault,          Trigger::Stop,          State::Stopping},
    {State::Fault,          Trigger::FaultTimeout,  State::Stopping},
    {State::Stopping,       Trigger::Halted,        State::Stopped},
    {State::Stopping,       Trigger::Disconnected,  State::Stopping},
}};
// clang-format on

// The state after `trigger` in `from`, or nullopt when the table has no such row.
std::optional<State> next_state(State from, Trigger trigger);
// A run is in progress: Start is refused, Stop is meaningful.
bool running(State s);

class RefusedTransition : public Error {
public:
    using Error::Error;
};

// Holds the current state and runs exit(from), entry(to) and the observer on every transition.
class StateMachine {
public:
    using Action = std::function<void()>;
    using Observer = std::function<void(State from, Trigger trigger, State to, const std::string& why)>;

    explicit StateMachine(Observer observer) : observer_(std::move(observer)) {}
    void on_entry(State s, Action a) { entry_[static_cast<int>(s)] = std::move(a); }
    void on_exit(State s, Action a) { exit_[static_cast<int>(s)] = std::move(a); }

    State state() const { return state_; }
    // Applies the table. Throws RefusedTransition (naming state and trigger) when it has no row.
    State fire(Trigger trigger, const std::string& why = {});
    // Like fire(), but returns false instead of throwing.
    bool try_fire(Trigger trigger, const std::string& why = {});

private:
    State state_ = State::Idle;
    std::array<Action, state_count> entry_{}, exit_{};
    Observer observer_;
};

}  // namespace alignd::daemon
