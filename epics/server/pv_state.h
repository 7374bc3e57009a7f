// Internal: the immutable snapshot of a PV that encoders read without holding its lock, and
// the conversion of any Value to the PV's canonical native form.
#pragma once

#include <cstdint>
#include <memory>

#include "epics/server.h"

namespace alignd::epics::server {

struct PvState {
    Value value;
    Alarm alarm;
    Timestamp stamp;
    std::shared_ptr<const Metadata> meta;
    // One more for every state a PV stores: an update already sent for a sequence number is not
    // sent again, however often the notification and the encoder interleave.
    std::uint64_t sequence = 0;
};

// The canonical stored form of a value for a PV of `type` with `max_count` elements: scalars
// for max_count 1 (double, int32 or string), else an array of the native element type (a Short
// PV also keeps uint16 arrays as they are). Values already in that form are shared, not copied.
// Throws ServerError (naming `what`) when the count exceeds max_count or a string is no number.
Value to_native(NativeType type, std::size_t max_count, const Value& v, const Metadata& meta,
                const std::string& what);

// Event bits (caeventmask.h), plus a private bit for access-rights changes.
inline constexpr std::uint16_t DBE_VALUE = 1, DBE_LOG = 2, DBE_ALARM = 4, DBE_PROPERTY = 8,
                               kAccessChanged = 0x100;

}  // namespace alignd::epics::server
