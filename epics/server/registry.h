// Internal: the name -> PV table shared by the UDP responder and the circuits.
#pragma once

#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>

#include "epics/server.h"

namespace alignd::epics::server {

// "NAME.VAL" and "NAME" are one PV (rsrv's dbNameToAddr defaults the field to VAL).
inline std::string_view canonical_name(std::string_view name) {
    if (name.size() > 4 && name.substr(name.size() - 4) == ".VAL") name.remove_suffix(4);
    return name;
}

class Registry {
public:
    bool add(std::string name, SharedPV pv) {
        std::lock_guard lock(mu_);
        return pvs_.emplace(std::string(canonical_name(name)), std::move(pv)).second;
    }
    bool remove(std::string_view name) {
        std::lock_guard lock(mu_);
        auto it = pvs_.find(canonical_name(name));
        if (it == pvs_.end()) return false;
        pvs_.erase(it);
        return true;
    }
    std::optional<SharedPV> find(std::string_view name) const {
        std::lock_guard lock(mu_);
        auto it = pvs_.find(canonical_name(name));
        if (it == pvs_.end()) return std::nullopt;
        return it->second;
    }

private:
    mutable std::mutex mu_;
    std::map<std::string, SharedPV, std::less<>> pvs_;
};

}  // namespace alignd::epics::server
