// alignd-bench <suite> [--quick] [suite options]: runs one benchmark suite and prints JSON lines.
#include <exception>
#include <iostream>
#include <string>
#include <string_view>

#include "bench/bench.h"

namespace {
void usage() {
    std::cerr << "usage: alignd-bench <suite> [--quick] [options]\n       alignd-bench list\nsuites:";
    for (const auto& s : alignd::bench::suites()) std::cerr << ' ' << s.name;
    std::cerr << "\n";
}
}  // namespace

int main(int argc, char** argv) {
    if (argc < 2) {
        usage();
        return 2;
    }
    const std::string_view name = argv[1];
    if (name == "list") {
        for (const auto& s : alignd::bench::suites()) std::cout << s.name << "\n";
        return 0;
    }
    alignd::bench::Args args;
    for (int i = 2; i < argc; ++i) {
        std::string a = argv[i];
        if (a == "--quick") args.quick = true;
        else args.rest.push_back(a);
    }
    for (const auto& s : alignd::bench::suites()) {
        if (s.name == name) {
            try {
                s.run(args);
                return 0;
            } catch (const std::exception& e) {
                std::cerr << "alignd-bench " << name << ": " << e.what() << "\n";
                return 1;
            }
        }
    }
    std::cerr << "alignd-bench: unknown suite '" << name << "'\n";
    usage();
    return 2;
}
