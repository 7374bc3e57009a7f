// Internal: the state behind a PutOperation handle.
#pragma once

#include <atomic>
#include <memory>
#include <string>

#include "epics/server.h"
#include "epics/server/notifier.h"

namespace alignd::epics {

struct PutOperation::State {
    Value value;
    std::string host, user, pv_name;
    bool notify = false;
    std::weak_ptr<server::Circuit> circuit;
    std::shared_ptr<server::Notifier> notifier;
    std::uint32_t sid = 0, ioid = 0, count = 0;
    std::uint16_t command = 0, data_type = 0;
    std::atomic<bool> done{false};

    void finish(std::uint32_t status, std::string message);
    ~State();
};

}  // namespace alignd::epics
