#include "daemon/cli.h"

int main(int argc, char** argv) {
    return alignd::daemon::run_cli(argc, argv);
}
