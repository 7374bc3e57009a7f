// The report's model: an exact GP (ARD Matern 5/2, the project's core/gp) fitted on the valid
// samples' fitness against their readbacks, normalized by the search bounds. It is refitted from
// the journal rather than taken from the running agent, so that `alignd report RUN` draws the same
// slices after the daemon is gone.
#include <algorithm>
#include <cmath>
#include <numeric>

#include "core/classifier/dirichlet_classifier.h"
#include "core/gp/gp.h"
#include "core/gp/normalize.h"
#include "daemon/report/report.h"

namespace alignd::daemon {

ModelView model_view(const RunInfo& run, const std::vector<Sample>& samples) {
    ModelView view;
    const int d = static_cast<int>(run.dofs.size());
    std::vector<const Sample*> valid;
    for (const auto& s : samples)
        if (s.valid && s.fitness && std::isfinite(*s.fitness) && static_cast<int>(s.readbacks.size()) == d)
            valid.push_back(&s);
    if (d == 0 || static_cast<int>(valid.size()) < 3) {
        view.note =
            "Too few valid samples (" + std::to_string(valid.size()) + ") for a model of the fitness.";
        return view;
    }
    try {
        Eigen::VectorXd lower(d), upper(d);
        for (int j = 0; j < d; ++j) {
            lower[j] = run.lower[static_cast<std::size_t>(j)];
            upper[j] = run.upper[static_cast<std::size_t>(j)];
        }
        const gp::InputNormalizer norm(lower, upper);
        Eigen::MatrixXd X(static_cast<Eigen::Index>(valid.size()), d);
        Eigen::VectorXd y(static_cast<Eigen::Index>(valid.size()));
        Eigen::Index best = 0;
        for (std::size_t i = 0; i < valid.size(); ++i) {
            for (int j = 0; j < d; ++j)
                X(static_cast<Eigen::Index>(i), j) = valid[i]->readbacks[static_cast<std::size_t>(j)];
            y[static_cast<Eigen::Index>(i)] = *valid[i]->fitness;
            if (y[static_cast<Eigen::Index>(i)] > y[best]) best = static_cast<Eigen::Index>(i);
        }
        gp::GPOptions options;
        options.kernel.transform = kernel::TransformKind::ard;
        gp::GaussianProcess model(d, options);
        model.set_data(norm.to_unit(X), y);
        gp::FitOptions fit;
        fit.random_restarts = 2;
        model.fit(fit);

        const Eigen::VectorXd ls = model.lengthscales();
        for (int j = 0; j < d; ++j) view.importance.push_back(1.0 / ls[j]);
        std::vector<int> order(static_cast<std::size_t>(d));
        std::iota(order.begin(), order.end(), 0);
        std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
            return view.importance[static_cast<std::size_t>(a)] >
                   view.importance[static_cast<std::size_t>(b)];
        });

        // Validity map on the two most important DOFs: the project's Dirichlet classifier on every
        // sample's label, the other DOFs at the best point.
        if (d >= 2) {
            std::vector<const Sample*> all;
            for (const auto& s : samples) {
                bool finite = static_cast<int>(s.readbacks.size()) == d;
                for (double v : s.readbacks) finite = finite && std::isfinite(v);
                if (finite && s.phase != "best") all.push_back(&s);
            }
            Eigen::MatrixXd XA(static_cast<Eigen::Index>(all.size()), d);
            std::vector<int> labels;
            for (std::size_t i = 0; i < all.size(); ++i) {
                for (int j = 0; j < d; ++j)
                    XA(static_cast<Eigen::Index>(i), j) = all[i]->readbacks[static_cast<std::size_t>(j)];
                labels.push_back(all[i]->valid ? 1 : 0);
            }
            classifier::DirichletClassifier validity(d);
            validity.train(norm.to_unit(XA), labels);
            const int a = order[0], b2 = order[1];
            constexpr int g = 32;
            const Eigen::RowVectorXd at = norm.to_unit(Eigen::VectorXd(X.row(best).transpose())).transpose();
            Eigen::MatrixXd U = at.replicate(g * g, 1);
            for (int r = 0; r < g; ++r)
                for (int c = 0; c < g; ++c) {
                    U(r * g + c, a) = (c + 0.5) / g;
                    U(r * g + c, b2) = (r + 0.5) / g;
                }
            const Eigen::VectorXd p = validity.probability_valid(U);
            view.validity = {lower[a],
                             upper[a],
                             lower[b2],
                             upper[b2],
                             g,
                             g,
                             std::vector<double>(p.data(), p.data() + p.size())};
            view.map_a = a;
            view.map_b = b2;
        }

        // Slices through the best sample, 81 points across each DOF's search range.
        const Eigen::RowVectorXd through = norm.to_unit(Eigen::VectorXd(X.row(best).transpose())).transpose();
        constexpr int n = 81;
        for (int j = 0; j < d; ++j) {
            Eigen::MatrixXd U = through.replicate(n, 1);
            for (int i = 0; i < n; ++i) U(i, j) = static_cast<double>(i) / (n - 1);
            const MarginalPosterior post = model.marginal_posterior(U);
            ModelView::Slice s;
            s.dof = j;
            const Eigen::MatrixXd raw = norm.from_unit(U);
            for (int i = 0; i < n; ++i) {
                s.x.push_back(raw(i, j));
                s.mean.push_back(post.mean[i]);
                s.sd.push_back(std::sqrt(std::max(0.0, post.variance[i])));
            }
            view.slices.push_back(std::move(s));
        }
    } catch (const Error& e) {
        view.slices.clear();
        view.note = std::string("The fitness model could not be fitted: ") + e.what();
    }
    return view;
}

}  // namespace alignd::daemon
