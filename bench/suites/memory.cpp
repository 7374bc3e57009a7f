// Suite "memory": the machine's plain memory-pass rate, the baseline that other suites divide by.
#include <cstdint>
#include <cstring>
#include <numeric>
#include <vector>

#include "bench/bench.h"

namespace alignd::bench {

void bench_memory(const Args& args) {
    const std::vector<std::size_t> sizes = args.quick ? std::vector<std::size_t>{1u << 20, 8u << 20}
                                                      : std::vector<std::size_t>{1u << 20, 8u << 20, 32u << 20};
    for (std::size_t bytes : sizes) {
        std::vector<std::uint8_t> src(bytes, 1), dst(bytes);
        const int reps = args.quick ? 5 : 15;
        const double t_copy = median_seconds([&] { std::memcpy(dst.data(), src.data(), bytes); }, reps);
        std::uint64_t sink = 0;
        const double t_sum = median_seconds(
            [&] { sink += std::accumulate(src.begin(), src.end(), std::uint64_t{0}); }, reps);
        JsonLine("memory", "pass_" + std::to_string(bytes >> 20) + "MiB")
            .add("bytes", static_cast<std::int64_t>(bytes))
            .add("memcpy_ms", t_copy * 1e3)
            .add("memcpy_GBps", static_cast<double>(bytes) / t_copy / 1e9)
            .add("sum_ms", t_sum * 1e3)
            .add("checksum_ok", sink == static_cast<std::uint64_t>(bytes) * static_cast<std::uint64_t>(reps))
            .print();
    }
}

}  // namespace alignd::bench
