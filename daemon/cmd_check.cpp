// `alignd check`: nothing moves until the file is valid and the beamline answers as it says.
// Every PV is connected at once and waited for against one deadline; then each is reported
// (native type and count, units, control limits) and the configuration is compared with what the
// IOCs report: a motor's soft limits narrower than the configured hard limits, a camera image
// smaller than the ROI, a setpoint without write access, units that disagree.
#include "daemon/cmd_check.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <sstream>

#include "config/beamline.h"
#include "epics/client.h"

namespace alignd::daemon {
namespace {

using Clock = std::chrono::steady_clock;

// One PV to probe, and what it turned out to be.
struct Probe {
    std::string role;  // "dof kbv_pitch setpoint"
    std::string pv;
    bool numeric_value = false;  // read the value too (limits, sizes)
    std::unique_ptr<epics::Channel> channel;
    bool connected = false;
    epics::FieldType type = epics::FieldType::Unknown;
    std::size_t count = 0;
    bool writable = false;
    std::optional<epics::Control> control;
    std::optional<double> value;
    std::string error;
};

struct Args {
    std::string file;
    config::LoadOptions load = config::LoadOptions::from_env();
    double timeout = 5.0;
    bool connect = true;
};

std::string number(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%g", v);
    return buf;
}

Args parse(const std::vector<std::string>& args) {
    Args a;
    for (std::size_t i = 0; i < args.size(); ++i) {
        const std::string& s = args[i];
        auto next = [&]() -> const std::string& {
            if (i + 1 >= args.size()) throw InvalidInput(s + " needs a value");
            return args[++i];
        };
        if (s == "-m" || s == "--macro") {
            config::parse_macro_argument(next(), a.load.macros);
        } else if (s.rfind("-m", 0) == 0 && s.size() > 2 && s[2] != '-') {
            config::parse_macro_argument(s.substr(2), a.load.macros);
        } else if (s == "--timeout") {
            const std::string& v = next();
            char* end = nullptr;
            a.timeout = std::strtod(v.c_str(), &end);
            if (end != v.c_str() + v.size() || !(a.timeout > 0))
                throw InvalidInput("--timeout takes a positive number of seconds, not '" + v + "'");
        } else if (s == "--no-connect") {
            a.connect = false;
        } else if (!s.empty() && s[0] == '-') {
            throw InvalidInput("unknown option '" + s + "'");
        } else if (a.file.empty()) {
            a.file = s;
        } else {
            throw InvalidInput("one configuration file only ('" + a.file + "' and '" + s + "')");
        }
    }
    if (a.file.empty())
        throw InvalidInput("which configuration? usage: alignd check CONFIG [-m NAME=VALUE]...");
    return a;
}

class Report {
public:
    std::vector<Probe> probes;
    std::vector<std::string> mismatches;

    Probe& add(std::string role, std::string pv, bool numeric_value = false) {
        probes.push_back({std::move(role),
                          std::move(pv),
                          numeric_value,
                          nullptr,
                          false,
                          epics::FieldType::Unknown,
                          0,
                          false,
                          std::nullopt,
                          std::nullopt,
                          {}});
        return probes.back();
    }
    const Probe* find(const std::string& pv) const {
        for (const auto& p : probes)
            if (p.pv == pv) return &p;
        return nullptr;
    }
    std::optional<double> value(const std::string& pv) const {
        const Probe* p = find(pv);
        return p ? p->value : std::nullopt;
    }
};

void collect(const config::Beamline& b, Report& r) {
    for (const auto& d : b.dofs) {
        const std::string who = "dof " + d.name;
        if (d.has_motor_record()) {
            r.add(who + " setpoint", d.motor + ".VAL");
            r.add(who + " readback", d.motor + ".RBV");
            r.add(who + " done-moving", d.motor + ".DMOV");
            r.add(who + " high soft limit", d.motor + ".HLM", true);
            r.add(who + " low soft limit", d.motor + ".LLM", true);
            r.add(who + " speed", d.motor + ".VELO", true);
        } else if (!d.setpoint.empty()) {
            r.add(who + " setpoint", d.setpoint);
            if (!d.readback.empty() && d.readback != d.setpoint) r.add(who + " readback", d.readback);
        }
    }
    for (const auto& c : b.cameras) {
        const std::string who = "camera " + c.name;
        r.add(who + " image", c.pvs.array);
        r.add(who + " width", c.pvs.width, true);
        r.add(who + " height", c.pvs.height, true);
        if (!c.pvs.data_type.empty()) r.add(who + " data type", c.pvs.data_type);
        if (!c.pvs.acquire.empty()) r.add(who + " acquire", c.pvs.acquire);
        if (!c.pvs.counter.empty()) r.add(who + " counter", c.pvs.counter);
    }
    for (const auto& s : b.scalars) r.add("detector " + s.name, s.pv);
    if (!b.control.trigger.empty()) r.add("external trigger", b.control.trigger);
}

void connect(Report& r, double timeout) {
    epics::Context ctx;
    // Every channel first, so that the searches go out together; then one deadline for all.
    for (auto& p : r.probes) p.channel = std::make_unique<epics::Channel>(ctx, p.pv);
    const auto deadline = Clock::now() + std::chrono::duration<double>(timeout);
    for (auto& p : r.probes) {
        const double left = std::chrono::duration<double>(deadline - Clock::now()).count();
        try {
            p.channel->wait_connected(std::max(0.01, left));
        } catch (const epics::CaError&) {
            p.error = "not connected within " + number(timeout) + " s";
            continue;
        }
        p.connected = true;
        p.type = p.channel->native_type();
        p.count = p.channel->element_count();
        p.writable = p.channel->write_access();
        try {
            if (p.type != epics::FieldType::String) p.control = p.channel->control(timeout);
            if (p.numeric_value && p.type != epics::FieldType::String)
                p.value = p.channel->get<double>(timeout);
        } catch (const epics::CaError& e) {
            p.error = e.what();
        }
    }
    for (auto& p : r.probes) p.channel.reset();
}

void compare(const config::Beamline& b, Report& r) {
    auto mismatch = [&](std::string s) { r.mismatches.push_back(std::move(s)); };
    for (const auto& d : b.dofs) {
        const std::string who = "dof " + d.name;
        const std::string limits = "[" + number(d.limits.lo) + ", " + number(d.limits.hi) + "]";
        const Probe* sp = r.find(d.setpoint_pv());
        if (sp && sp->connected && !sp->writable)
            mismatch(who + ": no write access to " + sp->pv +
                     " from this host; ask for access or run from a host "
                     "that has it");
        if (sp && sp->control && !d.units.empty() && !sp->control->units.empty() &&
            sp->control->units != d.units)
            mismatch(who + ": " + sp->pv + " is in " + sp->control->units + ", the configuration says " +
                     d.units + "; make units: match the IOC (search and limits are in its units)");
        if (d.has_motor_record()) {
            const auto hlm = r.value(d.motor + ".HLM"), llm = r.value(d.motor + ".LLM");
            // HLM = LLM = 0 is the motor record's "no soft limits".
            if (hlm && llm && !(*hlm == 0 && *llm == 0) && (*llm > d.limits.lo || *hlm < d.limits.hi))
                mismatch(who + ": the motor's soft limits [" + number(*llm) + ", " + number(*hlm) +
                         "] are narrower than the configured limits " + limits +
                         "; narrow limits: to fit inside them or have the soft limits widened");
        } else if (sp && sp->control && sp->control->control_low < sp->control->control_high &&
                   (sp->control->control_low > d.limits.lo || sp->control->control_high < d.limits.hi)) {
            mismatch(who + ": " + sp->pv + " accepts [" + number(sp->control->control_low) + ", " +
                     number(sp->control->control_high) +
                     "] (DRVL/DRVH), narrower than the configured limits " + limits + "; narrow limits:");
        }
    }
    for (const auto& c : b.cameras) {
        const std::string who = "camera " + c.name;
        const auto w = r.value(c.pvs.width), h = r.value(c.pvs.height);
        if (c.roi && w && h && (c.roi->x + c.roi->width > *w || c.roi->y + c.roi->height > *h))
            mismatch(who + ": the image is " + number(*w) + " x " + number(*h) +
                     " pixels, smaller than the ROI [" + std::to_string(c.roi->x) + ", " +
                     std::to_string(c.roi->y) + ", " + std::to_string(c.roi->width) + ", " +
                     std::to_string(c.roi->height) + "]; fix roi: or the camera's size/binning");
        const Probe* img = r.find(c.pvs.array);
        if (img && img->connected && w && h && double(img->count) < *w * *h)
            mismatch(who + ": " + img->pv + " holds " + std::to_string(img->count) +
                     " elements, fewer than " + number(*w) + " x " + number(*h) +
                     "; raise the plugin's NELM or EPICS_CA_MAX_ARRAY_BYTES");
    }
}

void print_probe(std::ostream& os, const Probe& p) {
    os << (p.connected && p.error.empty() ? "  ok    " : "  FAIL  ") << p.pv;
    if (p.pv.size() < 36) os << std::string(36 - p.pv.size(), ' ');
    os << " " << p.role << ": ";
    if (!p.connected) {
        os << p.error << "\n";
        return;
    }
    os << epics::to_string(p.type) << "[" << p.count << "]";
    if (p.control) {
        if (!p.control->units.empty()) os << " " << p.control->units;
        if (p.control->control_low < p.control->control_high)
            os << " limits [" << number(p.control->control_low) << ", " << number(p.control->control_high)
               << "]";
    }
    if (p.value) os << " = " << number(*p.value);
    if (!p.writable) os << " (read-only)";
    if (!p.error.empty()) os << "; " << p.error;
    os << "\n";
}

}  // namespace

int cmd_check(const std::vector<std::string>& argv) {
    Args args;
    try {
        args = parse(argv);
    } catch (const InvalidInput& e) {
        std::cerr << "alignd check: " << e.what() << "\n";
        return 2;
    }
    config::Beamline b;
    try {
        b = config::load_file(args.file, args.load);
    } catch (const config::ConfigError& e) {
        for (const auto& d : e.diagnostics()) std::cerr << d.str() << "\n";
        std::cerr << args.file << ": " << e.diagnostics().size() << " error"
                  << (e.diagnostics().size() == 1 ? "" : "s") << "; nothing was connected\n";
        return 1;
    }
    int active = 0;
    for (const auto& d : b.dofs) active += d.active ? 1 : 0;
    std::cout << args.file << ": valid: " << b.dofs.size() << " dofs (" << active << " active), "
              << b.cameras.size() << " camera" << (b.cameras.size() == 1 ? "" : "s") << ", "
              << b.scalars.size() << " scalar detector" << (b.scalars.size() == 1 ? "" : "s") << ", "
              << b.objectives.size() << " objectives\n";
    if (!args.connect) return 0;

    Report r;
    collect(b, r);
    std::cout << "connecting " << r.probes.size() << " PVs (timeout " << number(args.timeout) << " s)\n";
    connect(r, args.timeout);
    compare(b, r);
    int failed = 0;
    for (const auto& p : r.probes) {
        print_probe(std::cout, p);
        failed += p.connected && p.error.empty() ? 0 : 1;
    }
    for (const auto& m : r.mismatches) std::cout << "  MISMATCH " << m << "\n";
    std::cout << "summary: " << r.probes.size() << " PVs, " << r.probes.size() - failed << " ok, " << failed
              << " failed, " << r.mismatches.size() << " mismatch" << (r.mismatches.size() == 1 ? "" : "es")
              << "\n";
    return failed == 0 && r.mismatches.empty() ? 0 : 1;
}

}  // namespace alignd::daemon
