// ScalarDetector: settle, then the mean of N readings with its standard error.
#include "epics/scalar_detector.h"

#include <algorithm>
#include <cmath>
#include <thread>

namespace alignd::epics {

ScalarDetector::ScalarDetector(const Context& ctx, ScalarDetectorConfig config)
    : cfg_(std::move(config)), ch_(ctx, cfg_.pv) {
    if (cfg_.name.empty()) cfg_.name = cfg_.pv;
    if (cfg_.average < 1)
        throw InvalidInput("detector '" + cfg_.name + "': average must be at least 1, got " +
                           std::to_string(cfg_.average));
    ch_.wait_connected(cfg_.connect_timeout);
}

ScalarReading ScalarDetector::read() const {
    if (cfg_.settle > 0) std::this_thread::sleep_for(std::chrono::duration<double>(cfg_.settle));
    ScalarReading r;
    double sum = 0, sum2 = 0;
    for (int i = 0; i < cfg_.average; ++i) {
        if (i > 0 && cfg_.interval > 0)
            std::this_thread::sleep_for(std::chrono::duration<double>(cfg_.interval));
        const auto v = ch_.get_timed<double>(cfg_.timeout);
        sum += v.value;
        sum2 += v.value * v.value;
        r.severity = std::max(r.severity, v.severity);
        ++r.count;
    }
    r.mean = sum / r.count;
    if (r.count > 1) {
        // Sample variance (Bessel-corrected), then the standard error of the mean.
        const double var = std::max(0.0, (sum2 - r.count * r.mean * r.mean) / (r.count - 1));
        r.std_error = std::sqrt(var / r.count);
    }
    return r;
}

}  // namespace alignd::epics
