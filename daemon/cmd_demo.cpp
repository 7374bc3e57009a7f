// alignd demo: the README's first command.
#include <iostream>

#include "daemon/commands.h"

namespace alignd::daemon {

int cmd_demo(const std::vector<std::string>&) {
    std::cout << "alignd demo: the daemon, twin and agent are not built yet.\n"
                 "What exists now: the build, the test suite (scripts/test.sh), alignd-bench memory.\n";
    return 0;
}

}  // namespace alignd::daemon
