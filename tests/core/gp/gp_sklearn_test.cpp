#include <catch2/catch.hpp>

#include <cmath>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include "core/gp/gp.h"

using namespace alignd;

namespace {

struct Case {
    std::string name, radial, transform;
    int d = 0, n = 0, q = 0;
    std::map<std::string, std::vector<double>> v;
};

std::vector<Case> read_cases() {
    std::ifstream in(std::string(ALIGND_SOURCE_DIR) + "/tests/data/gp_sklearn_reference.txt");
    REQUIRE(in.good());
    std::vector<Case> cases;
    std::string line;
    while (std::getline(in, line)) {
        std::istringstream s(line);
        std::string key;
        s >> key;
        if (key == "case") {
            cases.emplace_back();
            s >> cases.back().name >> cases.back().radial >> cases.back().transform >> cases.back().d >>
                cases.back().n >> cases.back().q;
        } else {
            auto& vec = cases.back().v[key];
            for (double x; s >> x;) vec.push_back(x);
        }
    }
    return cases;
}

Eigen::MatrixXd rows(const std::vector<double>& v, int n, int d) {
    Eigen::MatrixXd M(n, d);
    for (int i = 0; i < n; ++i)
        for (int j = 0; j < d; ++j) M(i, j) = v[static_cast<std::size_t>(i * d + j)];
    return M;
}

bool close(double a, double b, double rel) {
    return std::fabs(a - b) <= rel * std::max(std::fabs(b), 1e-300);
}

}  // namespace

TEST_CASE(
    "Posterior mean, std and log marginal likelihood equal scikit-learn's GaussianProcessRegressor to 1e-8") {
    const auto cases = read_cases();
    REQUIRE(cases.size() == 7);
    for (const auto& c : cases) {
        INFO("case " << c.name);
        gp::GPOptions opt;
        opt.kernel.radial = kernel::radial_from_string(c.radial);
        opt.kernel.transform = kernel::transform_from_string(c.transform);
        gp::GaussianProcess model(c.d, opt);
        model.set_data(rows(c.v.at("X"), c.n, c.d),
                       Eigen::Map<const Eigen::VectorXd>(c.v.at("y").data(), c.n));
        // Fixed hyperparameters; scikit-learn's normalize_y model has a zero mean after standardizing.
        Eigen::VectorXd theta = model.hyperparameters();
        const auto& tr = model.kernel().transform();
        theta(0) = std::log(c.v.at("outputscale")[0]);
        for (int i = 0; i < tr.num_lengthscales(); ++i)
            theta(1 + i) = std::log(c.v.at("lengthscales")[static_cast<std::size_t>(i)]);
        for (int i = 0; i < tr.num_skew(); ++i)
            theta(1 + tr.num_lengthscales() + i) = c.v.at("skew")[static_cast<std::size_t>(i)];
        theta(theta.size() - 2) = std::log(c.v.at("noise")[0]);
        theta(theta.size() - 1) = 0.0;
        model.set_hyperparameters(theta);
        REQUIRE(model.jitter() == 0.0);
        const Eigen::MatrixXd Xs = rows(c.v.at("Xs"), c.q, c.d);
        const Posterior p = model.posterior(Xs);
        const MarginalPosterior m = model.marginal_posterior(Xs);
        for (int i = 0; i < c.q; ++i) {
            const double mean = c.v.at("mean")[static_cast<std::size_t>(i)];
            const double sd = c.v.at("std")[static_cast<std::size_t>(i)];
            INFO("point " << i << ": mean " << p.mean(i) << " vs " << mean << ", std "
                          << std::sqrt(p.covariance(i, i)) << " vs " << sd);
            CHECK(close(p.mean(i), mean, 1e-8));
            CHECK(close(std::sqrt(p.covariance(i, i)), sd, 1e-8));
            CHECK(close(m.mean(i), mean, 1e-8));
            CHECK(close(std::sqrt(m.variance(i)), sd, 1e-8));
        }
        CHECK(close(model.log_marginal_likelihood(), c.v.at("lml")[0], 1e-8));
    }
}
