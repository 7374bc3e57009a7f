#include "daemon/service/instrument.h"

#include "core/imaging/analyzer.h"

namespace alignd::daemon {
namespace {

// "P:image1:ArrayData" minus "ArrayData": the plugin's own prefix.
std::string strip_suffix(const std::string& pv, const std::string& suffix) {
    if (pv.size() >= suffix.size() && pv.compare(pv.size() - suffix.size(), suffix.size(), suffix) == 0)
        return pv.substr(0, pv.size() - suffix.size());
    return {};
}

epics::MotorConfig motor_config(const config::Dof& d) {
    epics::MotorConfig m;
    m.dof = d.name;
    if (d.has_motor_record()) {
        m.record = d.motor;
    } else {
        m.setpoint = d.setpoint;
        m.readback = d.readback.empty() ? d.setpoint : d.readback;
    }
    m.limit_low = d.limits.lo;
    m.limit_high = d.limits.hi;
    m.backlash = d.approach == config::Approach::positive ? d.backlash : -d.backlash;
    m.tolerance = d.tolerance.value_or(0.0);
    m.settle = d.settle;
    m.speed = d.speed.value_or(0.0);
    return m;
}

epics::CameraConfig camera_config(const config::Camera& c) {
    epics::CameraConfig cc;
    cc.name = c.name;
    cc.prefix = "";
    cc.image = strip_suffix(c.pvs.array, "ArrayData");
    cc.cam = strip_suffix(c.pvs.acquire, "Acquire");
    if (cc.image.empty())
        throw InvalidInput("camera " + c.name + ": its array PV '" + c.pvs.array +
                           "' does not end in ArrayData");
    if (cc.cam.empty()) {
        cc.cam = strip_suffix(c.pvs.counter, "ArrayCounter_RBV");
        cc.trigger = epics::Trigger::Counter;
    }
    return cc;
}

}  // namespace

Instrument::Instrument(const epics::Context& ctx, const config::Beamline& beamline)
    : ctx_(ctx), beamline_(beamline) {}

Instrument::~Instrument() = default;

void Instrument::connect() {
    std::vector<std::unique_ptr<epics::Channel>> watch;
    for (const auto& d : beamline_.dofs)
        watch.push_back(std::make_unique<epics::Channel>(ctx_, d.readback_pv()));
    for (const auto& c : beamline_.cameras)
        watch.push_back(std::make_unique<epics::Channel>(ctx_, c.pvs.width));
    for (const auto& s : beamline_.scalars) watch.push_back(std::make_unique<epics::Channel>(ctx_, s.pv));
    std::vector<std::unique_ptr<epics::Motor>> motors;
    for (const auto& d : beamline_.dofs)
        motors.push_back(std::make_unique<epics::Motor>(ctx_, motor_config(d)));
    std::vector<std::unique_ptr<epics::Camera>> cameras;
    std::vector<std::unique_ptr<imaging::Analyzer>> analyzers;
    for (const auto& c : beamline_.cameras) {
        cameras.push_back(std::make_unique<epics::Camera>(ctx_, camera_config(c)));
        analyzers.push_back(std::make_unique<imaging::Analyzer>(c.analysis));
    }
    std::vector<std::unique_ptr<epics::ScalarDetector>> scalars;
    for (const auto& s : beamline_.scalars) {
        epics::ScalarDetectorConfig sc;
        sc.name = s.name;
        sc.pv = s.pv;
        sc.average = s.average;
        scalars.push_back(std::make_unique<epics::ScalarDetector>(ctx_, sc));
    }
    std::lock_guard<std::mutex> lock(m_);
    watch_ = std::move(watch);
    motors_ = std::move(motors);
    cameras_ = std::move(cameras);
    analyzers_ = std::move(analyzers);
    scalars_ = std::move(scalars);
}

std::string Instrument::disconnected_pv() const {
    std::lock_guard<std::mutex> lock(m_);
    for (const auto& w : watch_)
        if (!w->connected()) return w->name();
    return {};
}

std::vector<double> Instrument::positions() const {
    std::vector<double> out;
    for (const auto& m : motors_) out.push_back(m->position());
    return out;
}

std::vector<double> Instrument::move_to(const std::vector<double>& targets) {
    if (targets.size() != beamline_.dofs.size())
        throw InvalidInput("move: " + std::to_string(targets.size()) + " targets for " +
                           std::to_string(beamline_.dofs.size()) + " DOFs");
    // Checked here at every put, whatever the caller and the Motor check themselves.
    for (std::size_t i = 0; i < targets.size(); ++i) {
        const auto& d = beamline_.dofs[i];
        if (!(targets[i] >= d.limits.lo && targets[i] <= d.limits.hi))
            throw LimitViolation("refused: " + d.name + " target " + std::to_string(targets[i]) + " " +
                                 d.units + " is outside its hard limits [" + std::to_string(d.limits.lo) +
                                 ", " + std::to_string(d.limits.hi) + "] (" + d.setpoint_pv() + ")");
    }
    std::vector<epics::Motor*> motors;
    for (auto& m : motors_) motors.push_back(m.get());
    const auto results = epics::move_all(motors, targets);
    std::vector<double> rbv;
    for (const auto& r : results) rbv.push_back(r.readback);
    return rbv;
}

void Instrument::stop_all() {
    std::lock_guard<std::mutex> lock(m_);
    for (auto& m : motors_) {
        try {
            m->stop();
        } catch (const Error&) {
            // A motor that cannot be told to stop is reported by the move that fails; keep
            // stopping the others.
        }
    }
}

Measurement Instrument::measure(bool keep_frame) {
    Measurement out;
    std::vector<std::string> reasons;
    for (std::size_t c = 0; c < cameras_.size(); ++c) {
        const auto& cfg = beamline_.cameras[c];
        const epics::Frame frame = cameras_[c]->acquire(std::max(1, cfg.average));
        const imaging::BeamStats s = analyzers_[c]->analyze(frame.view());
        const std::string n = cfg.name + ".";
        const std::pair<const char*, double> fields[] = {
            {"flux", s.flux},
            {"peak", s.peak},
            {"centroid_x", s.centroid_x},
            {"centroid_y", s.centroid_y},
            {"sigma_x", s.sigma_x},
            {"sigma_y", s.sigma_y},
            {"covariance_xy", s.covariance_xy},
            {"sigma_xy", s.sigma_xy},
            {"fit_sigma_x", s.fit_sigma_x},
            {"fit_sigma_y", s.fit_sigma_y},
            {"fit_centroid_x", s.fit_centroid_x},
            {"fit_centroid_y", s.fit_centroid_y},
            {"background", s.background},
            {"noise", s.noise},
            {"snr", s.snr},
            {"beam_pixels", static_cast<double>(s.beam_pixels)},
            {"spots", static_cast<double>(s.spots)},
        };
        for (const auto& [k, v] : fields) {
            out.outputs[n + k] = v;
            out.image.emplace_back(n + k, v);
        }
        out.image.emplace_back(n + "saturated_pixels", s.saturated_pixels);
        out.image.emplace_back(n + "rejected_pixels", s.rejected_pixels);
        out.image.emplace_back(n + "frame_counter", static_cast<double>(frame.counter));
        if (!s.valid) reasons.push_back(cfg.name + ": " + s.reasons());
        if (keep_frame && c == 0) {
            out.width = frame.width;
            out.height = frame.height;
            out.frame.resize(frame.pixels());
            for (std::size_t i = 0; i < frame.pixels(); ++i) out.frame[i] = frame.at(i);
        }
    }
    for (std::size_t k = 0; k < scalars_.size(); ++k)
        out.outputs[beamline_.scalars[k].name] = scalars_[k]->read().mean;

    const config::Assessment a = config::assess(beamline_, out.outputs);
    if (!a.valid) reasons.push_back(a.reason);
    out.objectives = a.values;
    out.valid = reasons.empty();
    for (std::size_t i = 0; i < reasons.size(); ++i) out.reason += (i ? "; " : "") + reasons[i];
    return out;
}

}  // namespace alignd::daemon
