#include <malloc.h>

#include "daemon/cli.h"

int main(int argc, char** argv) {
    // glibc raises its mmap threshold to the size of each large block freed (up to 32 MiB), so the
    // models' n x n matrices (8 MB at n = 1000) soon come from the brk heap, which fragments and
    // never shrinks. A fixed threshold keeps blocks of 4 MiB and more in their own mappings, returned
    // to the system when freed: the 1000-evaluation tes8 run peaks at 232 MiB instead of 278 MiB,
    // at the same optimizer time (docs/daemon.md). Set here, once, before any thread starts.
    mallopt(M_MMAP_THRESHOLD, 4 << 20);
    return alignd::daemon::run_cli(argc, argv);
}
