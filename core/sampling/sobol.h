// Sobol low-discrepancy sequence (Bratley and Fox 1988, Gray-code order of Antonov and Saleev) with
// the direction numbers of Joe and Kuo (2008), file new-joe-kuo-6.21201, and optional scrambling: a
// random lower-triangular linear matrix scramble plus a digital shift (Matousek 1998), as in scipy's
// qmc.Sobol. 32-bit resolution.
#pragma once

#include <Eigen/Dense>
#include <cstdint>
#include <vector>

namespace alignd::sampling {

class SobolSequence {
public:
    // Throws InvalidInput unless 1 <= dim <= max_dim().
    SobolSequence(int dim, bool scramble = true, std::uint64_t seed = 0);
    static int max_dim();

    int dim() const { return dim_; }
    // The next n points (n x dim, in [0,1)). The first point of an unscrambled sequence is 0.
    Eigen::MatrixXd draw(int n);
    void skip(std::uint64_t n);
    void reset();

private:
    int dim_;
    std::vector<std::uint32_t> direction_;  // dim x 32, row-major
    std::vector<std::uint32_t> shift_;      // digital shift per dimension
    std::vector<std::uint32_t> state_;
    std::uint64_t index_ = 0;
};

// n points of a (scrambled, seeded) Sobol sequence in [0,1)^dim.
Eigen::MatrixXd sobol(int n, int dim, std::uint64_t seed = 0, bool scramble = true);

}  // namespace alignd::sampling
