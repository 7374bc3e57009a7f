// Internal: hands work from any thread (post, set_access, a late put completion) to the
// server's I/O thread, in order, and wakes it through an eventfd.
#pragma once

#include <deque>
#include <functional>
#include <memory>
#include <mutex>

namespace alignd::epics::server {

class Circuit;

class Notifier {
public:
    Notifier();
    ~Notifier();
    Notifier(const Notifier&) = delete;
    Notifier& operator=(const Notifier&) = delete;

    void push(std::function<void()> job);
    // Runs every queued job on the calling (I/O) thread; returns how many ran.
    std::size_t drain();
    int fd() const { return fd_; }

private:
    std::mutex mu_;
    std::deque<std::function<void()>> jobs_;
    int fd_ = -1;
};

// Something a PV tells about its changes: a channel (access rights) or a subscription. Owned by
// its circuit; the PV holds weak pointers. `circuit` is touched only on the I/O thread and is
// cleared when the circuit goes away.
struct Listener {
    std::shared_ptr<Notifier> notifier;
    std::uint16_t mask = 0;
    Circuit* circuit = nullptr;
    bool is_subscription = false;
};

}  // namespace alignd::epics::server
