// Internals of the CA client shared by its implementation files (never included outside
// epics/client/). This is where libca's API and the public types meet.
#pragma once

#include <condition_variable>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <unordered_map>

#include "epics/ca_api.h"
#include "epics/client.h"

namespace alignd::epics::detail {

// Marks the current thread as running inside a libca callback, where waiting on CA is forbidden.
struct CallbackScope {
    CallbackScope();
    ~CallbackScope();
    static bool active();
};

struct ContextState {
    explicit ContextState(const Config& cfg);
    ~ContextState();
    ContextState(const ContextState&) = delete;
    ContextState& operator=(const ContextState&) = delete;
    void attach() const;

    Config config;
    ca_client_context* ctx = nullptr;
};

// One outstanding get or put-callback. libca gets the raw pointer as its callback argument; the
// channel keeps the owning pointer until the callback ran or the channel is cleared (after
// ca_clear_channel returns no callback of that channel runs any more).
struct Pending {
    std::mutex m;
    std::condition_variable cv;
    bool done = false;
    int status = 0;
    // Runs on the libca thread with the reply (dbr may be null for puts).
    std::function<void(long type, long count, const void* dbr)> on_reply;
    std::function<void(bool ok, const std::string& message)> on_done;
    // Waits until done or the deadline; true when done.
    bool wait_until(std::chrono::steady_clock::time_point deadline);
};

struct ChannelState {
    ChannelState(std::shared_ptr<ContextState> c, std::string n, Channel::ConnectionCallback cb);
    ~ChannelState();
    ChannelState(const ChannelState&) = delete;
    ChannelState& operator=(const ChannelState&) = delete;

    void attach() const { context->attach(); }
    // Waits for connection until the deadline; throws CaError on timeout.
    void wait_connected_until(std::chrono::steady_clock::time_point deadline, const char* operation) const;
    std::shared_ptr<Pending> add_pending();
    std::shared_ptr<Pending> take_pending(Pending* p);

    std::shared_ptr<ContextState> context;
    std::string name;
    chid id = nullptr;
    Channel::ConnectionCallback on_connection;

    mutable std::mutex m;
    mutable std::condition_variable cv;
    bool connected = false;
    std::unordered_map<Pending*, std::shared_ptr<Pending>> pending;
};

struct SubscriptionState {
    ~SubscriptionState();
    std::shared_ptr<ChannelState> channel;
    evid id = nullptr;
    std::function<void(long type, long count, const void* dbr)> deliver;
};

struct PutState {
    std::shared_ptr<ChannelState> channel;
    std::shared_ptr<Pending> pending;
};

// The libca callback that completes a Pending (its usr argument is the Pending*, and the channel
// is found through ca_puser).
void pending_callback(event_handler_args args);

}  // namespace alignd::epics::detail
