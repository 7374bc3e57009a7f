#include "core/sampling/sobol.h"

#include <bit>
#include <random>
#include <string>

#include "core/error.h"
#include "core/sampling/sobol_direction_numbers.h"

namespace alignd::sampling {

namespace {

constexpr int kBits = 32;
constexpr double kScale = 1.0 / 4294967296.0;  // 2^-32

// Direction numbers v_1..v_32 of dimension `dim_index` (0-based) as 32-bit fractions: the Joe-Kuo
// recurrence v_k = a_1 v_{k-1} ^ ... ^ a_{s-1} v_{k-s+1} ^ v_{k-s} ^ (v_{k-s} >> s).
void direction_numbers(int dim_index, std::uint32_t* v) {
    if (dim_index == 0) {
        for (int k = 0; k < kBits; ++k) v[k] = 1u << (kBits - 1 - k);
        return;
    }
    const detail::JoeKuoRow& row = detail::kJoeKuo[dim_index - 1];
    const int s = row.s;
    for (int k = 0; k < s && k < kBits; ++k) v[k] = row.m[k] << (kBits - 1 - k);
    for (int k = s; k < kBits; ++k) {
        std::uint32_t x = v[k - s] ^ (v[k - s] >> s);
        for (int j = 1; j < s; ++j)
            if ((row.a >> (s - 1 - j)) & 1u) x ^= v[k - j];
        v[k] = x;
    }
}

}  // namespace

int SobolSequence::max_dim() {
    return detail::kJoeKuoRows + 1;
}

SobolSequence::SobolSequence(int dim, bool scramble, std::uint64_t seed) : dim_(dim) {
    if (dim < 1 || dim > max_dim())
        throw InvalidInput("Sobol sequence: dimension " + std::to_string(dim) + " outside [1, " +
                           std::to_string(max_dim()) + "]");
    const auto d = static_cast<std::size_t>(dim);
    direction_.resize(d * kBits);
    shift_.assign(d, 0u);
    for (int j = 0; j < dim; ++j) direction_numbers(j, &direction_[static_cast<std::size_t>(j) * kBits]);
    if (scramble) {
        // Linear matrix scramble: v' = L v over GF(2) with L random lower-triangular, unit
        // diagonal, in most-significant-bit-first coordinates; then a random digital shift.
        std::mt19937_64 rng(seed);
        for (std::size_t j = 0; j < d; ++j) {
            std::uint32_t mask[kBits];
            for (int b = 0; b < kBits; ++b) {
                const std::uint32_t own = 1u << (kBits - 1 - b);
                const std::uint32_t above = b == 0 ? 0u : ~((own << 1) - 1u);  // bits more significant
                mask[b] = own | (static_cast<std::uint32_t>(rng()) & above);
            }
            for (int k = 0; k < kBits; ++k) {
                const std::uint32_t v = direction_[j * kBits + static_cast<std::size_t>(k)];
                std::uint32_t out = 0;
                for (int b = 0; b < kBits; ++b)
                    out |= static_cast<std::uint32_t>(std::popcount(mask[b] & v) & 1) << (kBits - 1 - b);
                direction_[j * kBits + static_cast<std::size_t>(k)] = out;
            }
            shift_[j] = static_cast<std::uint32_t>(rng());
        }
    }
    reset();
}

void SobolSequence::reset() {
    state_ = shift_;
    index_ = 0;
}

void SobolSequence::skip(std::uint64_t n) {
    // Point i (Gray-code order) is the XOR of v_k over the set bits k of gray(i) = i ^ (i >> 1).
    index_ += n;
    const std::uint64_t gray = index_ ^ (index_ >> 1);
    for (int j = 0; j < dim_; ++j) {
        std::uint32_t x = shift_[static_cast<std::size_t>(j)];
        for (int k = 0; k < kBits; ++k)
            if ((gray >> k) & 1u)
                x ^= direction_[static_cast<std::size_t>(j) * kBits + static_cast<std::size_t>(k)];
        state_[static_cast<std::size_t>(j)] = x;
    }
}

Eigen::MatrixXd SobolSequence::draw(int n) {
    if (n < 0) throw InvalidInput("Sobol sequence: negative number of points " + std::to_string(n));
    Eigen::MatrixXd points(n, dim_);
    for (int i = 0; i < n; ++i) {
        if (index_ >= (std::uint64_t{1} << kBits))
            throw InvalidInput("Sobol sequence: more than 2^32 points requested");
        for (int j = 0; j < dim_; ++j) points(i, j) = state_[static_cast<std::size_t>(j)] * kScale;
        // Antonov-Saleev: the next point flips the direction number of the lowest zero bit of i
        // (there is none after the last of the 2^32 points).
        const int c = std::countr_one(index_);
        if (c < kBits)
            for (int j = 0; j < dim_; ++j)
                state_[static_cast<std::size_t>(j)] ^=
                    direction_[static_cast<std::size_t>(j) * kBits + static_cast<std::size_t>(c)];
        ++index_;
    }
    return points;
}

Eigen::MatrixXd sobol(int n, int dim, std::uint64_t seed, bool scramble) {
    SobolSequence seq(dim, scramble, seed);
    return seq.draw(n);
}

}  // namespace alignd::sampling
