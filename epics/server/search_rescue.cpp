// SearchRescue: the schedule of second answers to searches (see search_rescue.h for why).
#include "epics/server/search_rescue.h"

#include <algorithm>

namespace alignd::epics::server {

void SearchRescue::forget_old(Clock::time_point now) {
    while (!answered_.empty() && now - answered_.front().at > kKeep) answered_.pop_front();
    while (!closed_.empty() && now - closed_.front().at > kLookAhead) closed_.pop_front();
}

void SearchRescue::schedule(const Answered& a, Clock::time_point after) {
    for (const auto d : kDelays)
        if (scheduled_.size() < kMaxScheduled) scheduled_.push_back({{a.from, a.request}, after + d});
}

void SearchRescue::answered(const sockaddr_in& from, std::span<const std::uint8_t> request,
                            Clock::time_point now) {
    forget_old(now);
    Answered a{from, {request.begin(), request.end()}, now};
    // An emptied circuit of this host closed a moment ago: libca may still hold it.
    if (std::any_of(closed_.begin(), closed_.end(),
                    [&](const Closed& c) { return c.ip == from.sin_addr.s_addr; }))
        schedule(a, now);
    answered_.push_back(std::move(a));
    if (answered_.size() > kMaxAnswered) answered_.pop_front();
}

void SearchRescue::emptied_circuit_closed(std::uint32_t ip, Clock::time_point emptied_at,
                                          Clock::time_point now) {
    forget_old(now);
    for (const auto& a : answered_)
        if (a.from.sin_addr.s_addr == ip && a.at + kLookBack >= emptied_at) schedule(a, now);
    closed_.push_back({ip, now});
}

std::vector<SearchRescue::Due> SearchRescue::take_due(Clock::time_point now) {
    std::vector<Due> due;
    auto it =
        std::partition(scheduled_.begin(), scheduled_.end(), [&](const Scheduled& s) { return s.at > now; });
    for (auto i = it; i != scheduled_.end(); ++i) due.push_back(std::move(i->due));
    scheduled_.erase(it, scheduled_.end());
    return due;
}

std::optional<SearchRescue::Clock::time_point> SearchRescue::next_due() const {
    if (scheduled_.empty()) return std::nullopt;
    return std::min_element(scheduled_.begin(), scheduled_.end(),
                            [](const Scheduled& a, const Scheduled& b) { return a.at < b.at; })
        ->at;
}

}  // namespace alignd::epics::server
