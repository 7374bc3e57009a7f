#include "daemon/run_ref.h"

#include <cstdlib>

namespace alignd::daemon {

std::int64_t resolve_run(const Journal& journal, const std::string& ref) {
    if (ref == "last") {
        const auto runs = journal.runs();
        if (runs.empty()) throw JournalError("journal " + journal.path().string() + " holds no run yet");
        return runs.back().id;
    }
    char* end = nullptr;
    const long long id = std::strtoll(ref.c_str(), &end, 10);
    if (end == ref.c_str() || *end != '\0' || id <= 0)
        throw InvalidInput("RUN must be a run number or 'last', not '" + ref + "'");
    return journal.run(id).id;
}

}  // namespace alignd::daemon
