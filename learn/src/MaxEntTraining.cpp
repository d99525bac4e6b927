// MaxEnt IOC, training: demonstrations evaluated in parallel (a pool of workers, warm-started
// solves), the whitening transform, random initial weights, and trainMaxEnt, which checks its
// input and hands the search to the optimiser (TrainLoop.cpp).
#include "latnav/learn/MaxEntIoc.hpp"

#include "TrainLoop.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <condition_variable>
#include <functional>
#include <mutex>
#include <random>
#include <sstream>
#include <thread>

#include <Eigen/Eigenvalues>

namespace latnav::learn {

const char* toString(TrainStatus s) {
  switch (s) {
    case TrainStatus::Converged: return "converged";
    case TrainStatus::MaxIterations: return "max_iterations";
    case TrainStatus::Deadline: return "deadline";
    case TrainStatus::Cancelled: return "cancelled";
    case TrainStatus::LineSearchFailed: return "line_search_failed";
    case TrainStatus::SolverFailed: return "solver_failed";
  }
  return "?";
}

// Parallel evaluation and training

namespace {

struct EvalScratch {
  std::vector<IocWorkspace> workspaces;       //!< one per thread
  std::vector<std::vector<double>> warm;       //!< per demonstration: W of its last solve (training)
  bool useWarm = false;
  std::vector<std::vector<double>> gradients;  //!< one per demonstration (summed in order)
  std::vector<DemoEvaluation> results;
};

Objective evaluateWith(DemoPool& pool, EvalScratch& scratch, const std::vector<double>& theta,
                       const std::vector<Demonstration>& demos, const SolverOptions& options,
                       std::vector<double>* gradient) {
  scratch.workspaces.resize(static_cast<std::size_t>(pool.threads()));
  scratch.warm.resize(demos.size());
  return evaluateOnPool(pool, demos.size(), theta.size(), gradient, scratch.gradients, scratch.results,
                        [&](std::size_t i, int t, std::vector<double>* g) {
                          return evaluateDemonstration(theta, demos[i], scratch.workspaces[static_cast<std::size_t>(t)],
                                                       options, g, scratch.useWarm ? &scratch.warm[i] : nullptr);
                        });
}

}  // namespace

Objective evaluateAll(const std::vector<double>& theta, const std::vector<Demonstration>& demos,
                      std::vector<IocWorkspace>& workspaces, const SolverOptions& options,
                      std::vector<double>* gradient, int threads) {
  DemoPool pool(std::max(1, threads));
  EvalScratch scratch;
  scratch.workspaces = std::move(workspaces);
  auto obj = evaluateWith(pool, scratch, theta, demos, options, gradient);
  workspaces = std::move(scratch.workspaces);
  return obj;
}

std::vector<double> randomWeights(std::size_t count, std::uint64_t seed, double range) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> uni(-range, range);
  std::vector<double> theta(count);
  for (auto& t : theta) t = uni(rng);
  return theta;
}

//! The optimiser's coordinates z with theta = T z, T = (M + (l2 / N) I)^(-1/2) for M the second
//! moment of the features over the demonstrations' maps (cells sampled on a stride) and paths:
//! the weights of correlated features (blurred copies of one map, the bias) become independent
//! directions of about equal scale. The ridge penalty l2/2 |theta|^2 on the total likelihood of
//! N demonstrated cells adds l2 / N to the per-cell curvature in every direction; without it the
//! directions M hardly sees would make the ridge's curvature in z dominate (the search then
//! spends its iterations shrinking weights). Eigenvalues are floored at 1e-6 of the largest.
Eigen::MatrixXd whiteningTransform(const std::vector<Demonstration>& demos, double l2) {
  const std::size_t nf = demos.front().stack->count();
  Eigen::MatrixXd m = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(nf), static_cast<Eigen::Index>(nf));
  Eigen::VectorXd phi(static_cast<Eigen::Index>(nf));
  double count = 0.0;
  auto add = [&](const float* f) {
    for (std::size_t k = 0; k < nf; ++k) phi[static_cast<Eigen::Index>(k)] = static_cast<double>(f[k]);
    m.selfadjointView<Eigen::Lower>().rankUpdate(phi);
    count += 1.0;
  };
  const perception::FeatureStack* last = nullptr;
  for (const auto& d : demos) {
    const auto& st = *d.stack;
    const auto& g = st.geometry();
    for (const auto& c : d.cells) add(st.features(g.index(c.x, c.y)));
    if (d.stack.get() == last) continue;  // each map once
    last = d.stack.get();
    const std::size_t cells = g.cellCount();
    const std::size_t stride = std::max<std::size_t>(1, cells / 20000) | 1;  // odd: not aligned with rows
    for (std::size_t i = 0; i < cells; i += stride) add(st.features(i));
  }
  m = m.selfadjointView<Eigen::Lower>();
  m /= std::max(1.0, count);
  double pathCells = 0.0;
  for (const auto& d : demos) pathCells += static_cast<double>(d.cells.size());
  m.diagonal().array() += l2 / std::max(1.0, pathCells);
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(m);
  Eigen::VectorXd lambda = eig.eigenvalues();
  const double floor = std::max(1e-300, 1e-6 * lambda.maxCoeff());
  for (Eigen::Index k = 0; k < lambda.size(); ++k) lambda[k] = 1.0 / std::sqrt(std::max(lambda[k], floor));
  return eig.eigenvectors() * lambda.asDiagonal() * eig.eigenvectors().transpose();
}

core::Expected<TrainResult> trainMaxEnt(const std::vector<Demonstration>& demos, const std::vector<double>& theta0,
                                        const TrainOptions& options, core::StopCondition stop) {
  if (demos.empty()) return core::makeError("training: no demonstrations (at least one is needed)");
  const auto names = demos.front().stack->names();
  for (const auto& d : demos) {
    if (!d.stack) return core::makeError("training: demonstration " + d.name + " has no feature stack");
    if (d.stack->names() != names)
      return core::makeError("training: demonstration " + d.name + " has features that differ from those of " +
                             demos.front().name + " (all demonstrations need the same feature set)");
  }
  if (theta0.size() != names.size()) {
    std::ostringstream s;
    s << "training: initial weights: expected " << names.size() << " (one per feature), got " << theta0.size();
    return core::makeError(s.str());
  }
  for (double t : theta0)
    if (!std::isfinite(t)) return core::makeError("training: initial weights contain a value that is not finite");
  if (!(std::isfinite(options.l2) && options.l2 >= 0.0 && options.l2 <= 1e6))
    return core::makeError("training: l2 (the ridge penalty): expected a finite number in [0, 1e6], got " +
                           std::to_string(options.l2));
  if (options.maxIterations < 0)
    return core::makeError("training: max iterations: expected >= 0, got " + std::to_string(options.maxIterations));

  DemoPool pool(std::max(1, std::min<int>(options.threads, static_cast<int>(demos.size()))));
  EvalScratch scratch;
  scratch.useWarm = options.warmStart;
  const Eigen::MatrixXd transform = options.whiten ? whiteningTransform(demos, options.l2)
                                                   : Eigen::MatrixXd::Identity(static_cast<Eigen::Index>(theta0.size()),
                                                                               static_cast<Eigen::Index>(theta0.size()));
  const Evaluator evaluate = [&](const std::vector<double>& theta, const SolverOptions& solver,
                                 std::vector<double>* gradient) {
    return evaluateWith(pool, scratch, theta, demos, solver, gradient);
  };
  // Warm-started solves are dropped (from then on cold) when a line search fails.
  const auto dropWarm = [&] {
    if (!scratch.useWarm) return false;
    scratch.useWarm = false;
    return true;
  };
  return runLbfgsTraining(theta0, transform, static_cast<double>(demos.size()), options, stop, evaluate, dropWarm);
}

}  // namespace latnav::learn
