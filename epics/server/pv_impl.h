// Internal: the shared state behind a SharedPV handle.
#pragma once

#include <memory>
#include <mutex>
#include <optional>
#include <vector>

#include "epics/server.h"
#include "epics/server/notifier.h"
#include "epics/server/pv_state.h"

namespace alignd::epics {

struct SharedPV::Impl {
    NativeType type;
    std::size_t max_count;

    mutable std::mutex mu;
    std::shared_ptr<const server::PvState> state;
    Access access;
    std::shared_ptr<const PutHandler> handler;
    std::vector<std::weak_ptr<server::Listener>> listeners;
    Deadband deadband;
    // The values last announced with DBE_VALUE and with DBE_LOG (numeric scalars only).
    std::optional<double> last_value_event, last_log_event;

    std::shared_ptr<const server::PvState> snapshot() const {
        std::lock_guard lock(mu);
        return state;
    }
    Access access_rules() const {
        std::lock_guard lock(mu);
        return access;
    }
    std::shared_ptr<const PutHandler> put_handler() const {
        std::lock_guard lock(mu);
        return handler;
    }
    void attach(const std::shared_ptr<server::Listener>& l);
    // Tells every listener whose mask meets `events` (after the caller stored the new state).
    void notify(std::uint16_t events);
};

}  // namespace alignd::epics
