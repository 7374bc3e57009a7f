// Monte-Carlo fitness samples for a fitness that is not affine in the outputs: each output's GP is
// sampled pathwise with its own fixed base samples (the GPs are independent), and the fitness
// function is applied per sample. Gradients flow through the fitness function's gradient into each
// output's pathwise sample.
#pragma once

#include <functional>
#include <memory>
#include <vector>

#include "core/acquisition/sampler.h"

namespace alignd::composite {

class CompositeSampler : public acquisition::FitnessSampler {
public:
    using Fitness = std::function<double(const Eigen::VectorXd&)>;
    using FitnessGradient = std::function<Eigen::VectorXd(const Eigen::VectorXd&)>;

    // base_samples[k]: S x q_max standard-normal draws for output k (the same S for every output).
    CompositeSampler(std::vector<std::shared_ptr<const Model>> outputs,
                     std::vector<Eigen::MatrixXd> base_samples, Fitness fitness, FitnessGradient gradient);
    int dim() const override { return outputs_.front()->dim(); }
    int num_samples() const override { return static_cast<int>(samplers_.front().num_samples()); }
    int max_batch() const override;
    // mean is the Monte-Carlo average of the fitness samples (the fitness of the mean is biased).
    acquisition::PathwiseSamples sample(const Eigen::MatrixXd& X, bool with_gradient) const override;
    acquisition::PathwiseSamples sample_batches(const Eigen::MatrixXd& X, int q,
                                                int num_samples = 0) const override;

private:
    std::vector<std::shared_ptr<const Model>> outputs_;
    std::vector<acquisition::GaussianSampler> samplers_;
    Fitness fitness_;
    FitnessGradient gradient_;
};

}  // namespace alignd::composite
