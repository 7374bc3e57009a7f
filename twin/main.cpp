// alignd-twin: the simulated beamline served over Channel Access.
#include <iostream>

#include "twin/variants.h"

int main(int argc, char** argv) {
    (void)argv;
    std::cerr << "alignd-twin: the CA front end is not built yet; variants known:";
    for (const auto& v : alignd::twin::variant_names()) std::cerr << ' ' << v;
    std::cerr << "\n";
    return argc > 1 ? 2 : 1;
}
