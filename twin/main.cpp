// alignd-twin: the simulated beamline served over Channel Access (docs/twin.md).
//   alignd-twin --variant kb4|tes8 --prefix TWIN: --port N [--seed S] [--time-scale X]
//               [--camera WxH] [--bits 12|16]
//   alignd-twin --derive-optimum kb4|tes8    re-runs the dense search behind twin/variant.cpp
#include <signal.h>

#include <cstdio>
#include <iostream>
#include <string>

#include "core/error.h"
#include "twin/optimum_search.h"
#include "twin/server.h"

namespace {

using namespace alignd::twin;

int derive(const std::string& name) {
    const Variant v = make_variant(name);
    const Optics optics;
    SearchOptions options;
    options.starts = 8;
    options.final_step = 1e-5;
    const SearchResult r = derive_optimum(v, optics, options);
    std::printf("variant=%s fitness=%.6f evaluations=%d\n", v.name.c_str(), r.fitness, r.evaluations);
    for (std::size_t i = 0; i < v.dim(); ++i)
        std::printf("  %-11s %.5f %s\n", v.dofs[i].name.c_str(), r.x[i], v.dofs[i].egu.c_str());
    for (std::size_t i = 0; i < v.dim(); ++i) {
        if (v.dofs[i].element != Element::toroid) continue;
        const auto [lo, hi] = half_flux_bounds(v, optics, i);
        std::printf("  half SSA flux %-11s [%.5f, %.5f] %s\n", v.dofs[i].name.c_str(), lo, hi,
                    v.dofs[i].egu.c_str());
    }
    return 0;
}

[[noreturn]] void usage(const std::string& why) {
    std::cerr << "alignd-twin: " << why
              << "\nusage: alignd-twin --variant kb4|tes8 --prefix P --port N [--seed S] [--time-scale X]"
                 " [--camera WxH] [--bits 12|16]\n       alignd-twin --derive-optimum kb4|tes8\n";
    std::exit(2);
}

double number(const std::string& flag, const std::string& text) {
    try {
        std::size_t used = 0;
        const double v = std::stod(text, &used);
        if (used != text.size()) throw std::invalid_argument(text);
        return v;
    } catch (const std::exception&) {
        usage(flag + " needs a number, got '" + text + "'");
    }
}

}  // namespace

int main(int argc, char** argv) {
    ServeOptions o;
    try {
        for (int i = 1; i < argc; ++i) {
            const std::string a = argv[i];
            auto next = [&]() -> std::string {
                if (i + 1 >= argc) usage(a + " needs a value");
                return argv[++i];
            };
            if (a == "--derive-optimum") return derive(next());
            if (a == "--variant")
                o.beamline.variant = next();
            else if (a == "--prefix")
                o.prefix = next();
            else if (a == "--port") {
                const double p = number(a, next());
                if (p < 0 || p > 65535 || p != static_cast<int>(p)) usage("--port must be 0..65535");
                o.port = static_cast<std::uint16_t>(p);
            } else if (a == "--seed")
                o.beamline.seed = static_cast<std::uint64_t>(number(a, next()));
            else if (a == "--time-scale")
                o.time_scale = number(a, next());
            else if (a == "--camera") {
                const std::string s = next();
                const auto x = s.find('x');
                if (x == std::string::npos) usage("--camera takes WxH, e.g. 640x480");
                o.beamline.camera.width = static_cast<int>(number(a, s.substr(0, x)));
                o.beamline.camera.height = static_cast<int>(number(a, s.substr(x + 1)));
            } else if (a == "--bits")
                o.beamline.camera.bits = static_cast<int>(number(a, next()));
            else
                usage("unknown option '" + a + "'");
        }
        // SIGTERM and SIGINT are taken synchronously by this thread only: block them before any
        // thread starts, so that every thread inherits the mask.
        sigset_t stop_signals;
        sigemptyset(&stop_signals);
        sigaddset(&stop_signals, SIGTERM);
        sigaddset(&stop_signals, SIGINT);
        pthread_sigmask(SIG_BLOCK, &stop_signals, nullptr);
        TwinServer server(o);
        std::printf("alignd-twin ready: variant=%s prefix=%s port=%u\n", o.beamline.variant.c_str(),
                    o.prefix.c_str(), static_cast<unsigned>(server.port()));
        std::fflush(stdout);
        int sig = 0;
        sigwait(&stop_signals, &sig);
        std::fprintf(stderr, "alignd-twin: signal %d, stopping\n", sig);
        return 0;
    } catch (const alignd::Error& e) {
        std::cerr << "alignd-twin: " << e.what() << "\n";
        return 1;
    }
}
