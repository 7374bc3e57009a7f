// Internal: re-answers name searches that libca may have bound to a circuit it was tearing down.
//
// libca (7.0.3.1, cac::transferChanToVirtCircuit) shuts a circuit down as soon as its last
// channel is cleared, but keeps it in its server table until its threads have exited. A search
// reply that arrives in that window installs the new channel on the dying circuit; when the
// circuit is destroyed the channel goes to libca's disconnect governor, which searches again only
// on its next 10 s tick (beacons do not shorten it). A second reply after the circuit is gone is
// not a duplicate for libca (the channel's address is unknown again): it takes the channel out of
// the governor and connects it on a new circuit. Replies that arrive when the channel is already
// connected, or cleared, are ignored by libca.
//
// So: every answered search is remembered for a short while; when a circuit from the same client
// host closes after it was emptied, the searches answered around that time are answered again
// shortly after the close (twice, for slow clients), and so are searches answered soon after it.
#pragma once

#include <netinet/in.h>

#include <chrono>
#include <cstdint>
#include <deque>
#include <optional>
#include <span>
#include <vector>

namespace alignd::epics::server {

class SearchRescue {
public:
    using Clock = std::chrono::steady_clock;

    struct Due {
        sockaddr_in to{};
        std::vector<std::uint8_t> request;  // the client's search datagram, to be answered again
    };

    // A search datagram from `from` was answered (at least one name is served here).
    void answered(const sockaddr_in& from, std::span<const std::uint8_t> request, Clock::time_point now);
    // A circuit from client host `ip` (network order) closed after its last channel went at
    // `emptied_at`.
    void emptied_circuit_closed(std::uint32_t ip, Clock::time_point emptied_at, Clock::time_point now);
    // The re-answers due at `now`, removed from the schedule.
    std::vector<Due> take_due(Clock::time_point now);
    std::optional<Clock::time_point> next_due() const;

    // Searches answered this long before a circuit was emptied (a search may overtake the clear
    // that libca sent before it), or while it was closing, are answered again.
    static constexpr auto kLookBack = std::chrono::milliseconds(100);
    // Searches answered this long after such a close are answered again too (libca takes a few
    // milliseconds after the close to forget the circuit; more on a loaded host).
    static constexpr auto kLookAhead = std::chrono::milliseconds(200);
    static constexpr auto kKeep = std::chrono::seconds(2);  // how long answered searches are remembered
    // Bounds against a search storm: the oldest answered searches are forgotten first, and no
    // re-answer is scheduled beyond kMaxScheduled.
    static constexpr std::size_t kMaxAnswered = 4096, kMaxScheduled = 8192;
    // When the answers go out again, after the close (or after the answer, if later).
    static constexpr std::chrono::milliseconds kDelays[2] = {std::chrono::milliseconds(30),
                                                             std::chrono::milliseconds(300)};

private:
    struct Answered {
        sockaddr_in from{};
        std::vector<std::uint8_t> request;
        Clock::time_point at;
    };
    struct Scheduled {
        Due due;
        Clock::time_point at;
    };
    struct Closed {
        std::uint32_t ip = 0;
        Clock::time_point at;
    };
    void schedule(const Answered& a, Clock::time_point after);
    void forget_old(Clock::time_point now);

    std::deque<Answered> answered_;  // the last kLookBack of answered searches
    std::deque<Closed> closed_;      // emptied circuits closed in the last kLookAhead
    std::vector<Scheduled> scheduled_;
};

}  // namespace alignd::epics::server
