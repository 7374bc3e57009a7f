// How a GP's hyperparameters are fitted, and what the fit reports.
#pragma once

#include <cstdint>
#include <vector>

namespace alignd::gp {

struct FitOptions {
    // Restarts from points drawn from the priors (within bounds), in addition to the warm start.
    int random_restarts = 2;
    // Start once from the previous fit's hyperparameters (or, before any fit, the prior modes with
    // every lengthscale at the median pairwise distance of the inputs, so that the first start's
    // kernel matrix is neither flat nor diagonal).
    bool warm_start = true;
    int max_iterations = 150;  // objective evaluations per restart (NLopt maxeval)
    double ftol_rel = 1e-5;    // relative tolerance on the objective
    double xtol_rel = 1e-6;    // relative tolerance on the log-hyperparameters
    std::uint64_t seed = 0;    // for the random restarts
    // With several starts, each first runs this many evaluations; only the best then continues (up
    // to max_iterations in all), a successive-halving screen that spends the budget on the start
    // most likely to win. 0: every start runs to max_iterations.
    int screening_iterations = 30;
};

struct FitReport {
    double objective = 0.0;                // penalized objective, log p(y|theta) + log p(theta)
    double log_marginal_likelihood = 0.0;  // log p(y|theta) at the optimum (standardized y)
    int iterations = 0;                    // objective evaluations of the winning restart
    int total_evaluations = 0;             // over all restarts
    double seconds = 0.0;
    int winning_restart = 0;                 // 0 = the warm start (or prior mode), 1.. = random restarts
    std::vector<double> restart_objectives;  // final objective of each restart, in order
};

}  // namespace alignd::gp
