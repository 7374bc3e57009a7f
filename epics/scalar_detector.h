// ScalarDetector: one number per observation (an ion chamber, a diode, a Stats plugin value),
// read after a settle delay, optionally averaged over N readings.
#pragma once

#include <string>

#include "epics/client.h"

namespace alignd::epics {

struct ScalarDetectorConfig {
    std::string name;      // for messages
    std::string pv;        // e.g. "TWIN:Stats1:Total_RBV"
    double settle = 0;     // seconds to wait before the first reading
    int average = 1;       // readings averaged
    double interval = 0;   // seconds between readings
    double timeout = 5.0;  // per reading
    double connect_timeout = 5.0;
};

struct ScalarReading {
    double mean = 0;
    double std_error = 0;  // standard error of the mean (0 for one reading)
    int count = 0;
    AlarmSeverity severity = AlarmSeverity::None;  // the worst severity seen
};

class ScalarDetector {
public:
    ScalarDetector(const Context& ctx, ScalarDetectorConfig config);
    const ScalarDetectorConfig& config() const { return cfg_; }
    // Waits `settle`, then reads `average` times (`interval` apart). Throws CaError naming the PV.
    ScalarReading read() const;

private:
    ScalarDetectorConfig cfg_;
    Channel ch_;
};

}  // namespace alignd::epics
