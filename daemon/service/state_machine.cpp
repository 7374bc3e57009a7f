#include "daemon/service/state_machine.h"

namespace alignd::daemon {

std::string_view name(State s) {
    switch (s) {
        case State::Idle:
            return "Idle";
        case State::Connecting:
            return "Connecting";
        case State::Sampling:
            return "Sampling";
        case State::Optimizing:
            return "Optimizing";
        case State::MovingToBest:
            return "MovingToBest";
        case State::Converged:
            return "Converged";
        case State::Stopping:
            return "Stopping";
        case State::Stopped:
            return "Stopped";
        case State::Fault:
            return "Fault";
    }
    return "?";
}

std::string_view name(Trigger t) {
    switch (t) {
        case Trigger::Start:
            return "Start";
        case Trigger::Connected:
            return "Connected";
        case Trigger::InitialDone:
            return "InitialDone";
        case Trigger::Converge:
            return "Converge";
        case Trigger::Arrived:
            return "Arrived";
        case Trigger::Stop:
            return "Stop";
        case Trigger::Halted:
            return "Halted";
        case Trigger::Disconnected:
            return "Disconnected";
        case Trigger::Reconnected:
            return "Reconnected";
        case Trigger::FaultTimeout:
            return "FaultTimeout";
    }
    return "?";
}

std::vector<std::string> state_names() {
    std::vector<std::string> out;
    for (int i = 0; i < state_count; ++i) out.emplace_back(name(static_cast<State>(i)));
    return out;
}

std::optional<State> next_state(State from, Trigger trigger) {
    for (const auto& t : transitions)
        if (t.from == from && t.trigger == trigger) return t.to;
    return std::nullopt;
}

bool running(State s) {
    return s != State::Idle && s != State::Converged && s != State::Stopped;
}

State StateMachine::fire(Trigger trigger, const std::string& why) {
    const auto to = next_state(state_, trigger);
    if (!to)
        throw RefusedTransition("state " + std::string(name(state_)) + " does not accept " +
                                std::string(name(trigger)));
    const State from = state_;
    if (*to != from && exit_[static_cast<int>(from)]) exit_[static_cast<int>(from)]();
    state_ = *to;
    if (observer_) observer_(from, trigger, *to, why);
    if (*to != from && entry_[static_cast<int>(*to)]) entry_[static_cast<int>(*to)]();
    return state_;
}

bool StateMachine::try_fire(Trigger trigger, const std::string& why) {
    if (!next_state(state_, trigger)) return false;
    fire(trigger, why);
    return true;
}

}  // namespace alignd::daemon
