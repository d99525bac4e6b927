// The optimiser both MaxEnt learners share (TrainLoop.hpp): L-BFGS ascent in whitened
// coordinates with a backtracking line search and an adaptive solver tolerance.
#include "TrainLoop.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <sstream>

#include <Eigen/LU>

namespace latnav::learn {

namespace {

double dot(const std::vector<double>& a, const std::vector<double>& b) {
  double s = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) s += a[i] * b[i];
  return s;
}
double infNorm(const std::vector<double>& a) {
  double m = 0.0;
  for (double v : a) m = std::max(m, std::abs(v));
  return m;
}

// Steps shorter than this (largest coordinate change) are not tried: the line search has failed.
constexpr double kSmallestStep = 1e-10;

// The L-BFGS memory: a ring of the last M steps s and gradient changes y, allocated once (no
// allocation per iteration).
class LbfgsMemory {
 public:
  LbfgsMemory(std::size_t memory, std::size_t n)
      : s_(memory, std::vector<double>(n)), y_(memory, std::vector<double>(n)), rho_(memory), alpha_(memory) {}
  bool empty() const { return stored_ == 0; }
  void clear() { stored_ = 0; }
  //! dir = -H grad, H the inverse Hessian estimate (two-loop recursion; the gradient when empty).
  void direction(const std::vector<double>& grad, std::vector<double>& dir) {
    const std::size_t n = grad.size();
    for (std::size_t i = 0; i < n; ++i) dir[i] = -grad[i];
    for (std::size_t j = stored_; j-- > 0;) {
      const std::size_t q = slot(j);
      alpha_[q] = rho_[q] * dot(s_[q], dir);
      for (std::size_t i = 0; i < n; ++i) dir[i] -= alpha_[q] * y_[q][i];
    }
    if (stored_ > 0) {
      const std::size_t q = slot(stored_ - 1);
      const double gamma = dot(s_[q], y_[q]) / dot(y_[q], y_[q]);
      for (auto& d : dir) d *= gamma;
    }
    for (std::size_t j = 0; j < stored_; ++j) {
      const std::size_t q = slot(j);
      const double beta = rho_[q] * dot(y_[q], dir);
      for (std::size_t i = 0; i < n; ++i) dir[i] += s_[q][i] * (alpha_[q] - beta);
    }
  }
  //! Keeps the pair (swapping their contents in) when its curvature s.y is clearly positive.
  void push(std::vector<double>& s, std::vector<double>& y) {
    const double sy = dot(s, y);
    if (!(sy > 1e-12 * std::sqrt(dot(s, s) * dot(y, y)))) return;
    s_[next_].swap(s);
    y_[next_].swap(y);
    rho_[next_] = 1.0 / sy;
    next_ = (next_ + 1) % s_.size();
    stored_ = std::min(stored_ + 1, s_.size());
  }

 private:
  std::size_t slot(std::size_t j) const { return (next_ + s_.size() - stored_ + j) % s_.size(); }  // j = 0: oldest
  std::vector<std::vector<double>> s_, y_;
  std::vector<double> rho_, alpha_;
  std::size_t stored_ = 0, next_ = 0;  // entries in the ring; slot of the next one
};

// Why the stop condition stopped training, as a status and message.
void stopStatus(const core::StopCondition& stop, TrainResult& result) {
  switch (stop.reason()) {
    case core::StopReason::Cancelled:
      result.status = TrainStatus::Cancelled;
      result.message = "cancelled";
      break;
    case core::StopReason::MaxIterations:
      result.status = TrainStatus::MaxIterations;
      result.message = "the stop condition's iteration limit was reached";
      break;
    default:
      result.status = TrainStatus::Deadline;
      result.message = "the time budget ran out";
  }
}

enum class SearchOutcome { Accepted, Failed, OutOfTime };

// What the search minimises, F = -LL + l2/2 |theta|^2, in its coordinates z, theta = T z
// (whitened features, or T = I). Inexact evaluations while far from the optimum: the solver's
// tolerance follows the last iteration's gain (its error in the total LL stays about 1/50 of that
// gain), down to the configured tolerance near convergence.
class SearchObjective {
 public:
  SearchObjective(const Eigen::MatrixXd& transform, const Evaluator& evaluate, const TrainOptions& options,
                  const SolverOptions& solverOptions, double demoCount)
      : solver(solverOptions), transform_(transform), evaluate_(evaluate), options_(options), demoCount_(demoCount),
        thetaAt_(static_cast<std::size_t>(transform.rows())), gradTheta_(thetaAt_.size()) {}

  double operator()(const std::vector<double>& z, std::vector<double>& grad, bool& ok) {
    const std::size_t n = z.size();
    const auto ni = static_cast<Eigen::Index>(n);
    if (options_.adaptiveTolerance)
      solver.tolerance = std::clamp(0.01 * lastGain / demoCount_, options_.solver.tolerance,
                                    std::max(options_.solver.tolerance, 1e-4));
    toTheta(z, thetaAt_);
    const Objective o = evaluate_(thetaAt_, solver, &gradTheta_);
    ok = o.converged;
    double f = -o.logLikelihood + 0.5 * options_.l2 * dot(thetaAt_, thetaAt_);
    for (std::size_t i = 0; i < n; ++i) gradTheta_[i] = -gradTheta_[i] + options_.l2 * thetaAt_[i];
    // dF/dz = T^T dF/dtheta (T is symmetric).
    Eigen::Map<Eigen::VectorXd>(grad.data(), ni).noalias() =
        transform_.transpose() * Eigen::Map<const Eigen::VectorXd>(gradTheta_.data(), ni);
    return f;
  }
  void toTheta(const std::vector<double>& z, std::vector<double>& th) const {
    const auto ni = static_cast<Eigen::Index>(z.size());
    Eigen::Map<Eigen::VectorXd>(th.data(), ni).noalias() = transform_ * Eigen::Map<const Eigen::VectorXd>(z.data(), ni);
  }
  //! |dF/dtheta| (largest component) at the last point evaluated.
  double gradientNorm() const { return infNorm(gradTheta_); }
  //! The exact likelihood at theta, at the configured tolerance; NaN when the solve fails.
  double exactLikelihood(const std::vector<double>& theta) {
    solver.tolerance = options_.solver.tolerance;
    const Objective o = evaluate_(theta, solver, nullptr);
    return o.converged ? o.logLikelihood : std::numeric_limits<double>::quiet_NaN();
  }

  SolverOptions solver;
  double lastGain = 0.0;  //!< the first evaluation (the initial likelihood reported) is exact

 private:
  const Eigen::MatrixXd& transform_;
  const Evaluator& evaluate_;
  const TrainOptions& options_;
  double demoCount_;
  std::vector<double> thetaAt_, gradTheta_;
};

}  // namespace

TrainResult runLbfgsTraining(const std::vector<double>& theta0, const Eigen::MatrixXd& transform, double demoCount,
                             const TrainOptions& options, core::StopCondition stop, const Evaluator& evaluate,
                             const std::function<bool()>& dropWarmStart) {
  const double nd = demoCount;
  const std::size_t n = theta0.size();
  const auto t0 = core::StopCondition::Clock::now();
  auto elapsed = [&] { return std::chrono::duration<double>(core::StopCondition::Clock::now() - t0).count(); };
  SolverOptions solver = options.solver;
  if (stop.hasDeadline())
    solver.deadline = core::StopCondition::Clock::now() +
                      std::chrono::duration_cast<core::StopCondition::Clock::duration>(
                          std::chrono::duration<double>(std::max(0.0, stop.secondsLeft())));

  SearchObjective objective(transform, evaluate, options, solver, nd);
  const auto ni = static_cast<Eigen::Index>(n);
  TrainResult result;
  std::vector<double> theta(n), grad(n), trial(n), trialGrad(n), dir(n), thetaNew(n);
  Eigen::Map<Eigen::VectorXd>(theta.data(), ni) =
      transform.partialPivLu().solve(Eigen::Map<const Eigen::VectorXd>(theta0.data(), ni));
  bool ok = true;
  double f = objective(theta, grad, ok);
  result.evaluations = 1;
  if (!ok || !std::isfinite(f)) {
    result.theta = theta0;
    result.status = stop.checkNow() ? TrainStatus::Deadline : TrainStatus::SolverFailed;
    result.logLikelihood = -f;
    result.initialLogLikelihood = result.logLikelihood;  // the same weights (NaN when cut off, not 0)
    result.message = result.status == TrainStatus::Deadline
                         ? "the time budget ran out during the first evaluation"
                         : "the soft value iteration did not converge for the initial weights";
    return result;
  }
  // Reported likelihoods are without the ridge penalty (the search maximises LL - l2/2 |theta|^2).
  const auto plain = [&](const std::vector<double>& th, double fv) { return -fv + 0.5 * options.l2 * dot(th, th); };
  result.initialLogLikelihood = plain(theta0, f);
  result.theta = theta0;
  result.logLikelihood = plain(theta0, f);
  result.history.push_back({0, result.logLikelihood, objective.gradientNorm(), 0.0, 1, elapsed()});

  LbfgsMemory memory(static_cast<std::size_t>(std::max(1, options.lbfgsMemory)), n);
  std::vector<double> sStep(n), yStep(n);
  // Backtracking (Armijo) from `step` along dir: trial, trialGrad and fNew hold the accepted point.
  double fNew = f;
  const auto lineSearch = [&](double step, double slope) {
    const double dirNorm = infNorm(dir);
    for (int ls = 0; ls < 40 && step * dirNorm > kSmallestStep; ++ls) {
      for (std::size_t i = 0; i < n; ++i) trial[i] = theta[i] + step * dir[i];
      bool trialOk = true;
      fNew = objective(trial, trialGrad, trialOk);
      ++result.evaluations;
      if (trialOk && std::isfinite(fNew) && fNew <= f + 1e-4 * step * slope) return SearchOutcome::Accepted;
      if (stop.checkNow()) return SearchOutcome::OutOfTime;
      step *= 0.5;
    }
    return SearchOutcome::Failed;
  };
  result.history.reserve(static_cast<std::size_t>(std::max(0, options.maxIterations)) + 1);
  result.status = TrainStatus::MaxIterations;
  result.message = "the iteration limit was reached";
  for (int it = 1; it <= options.maxIterations; ++it) {
    if (stop.shouldStop(static_cast<std::uint64_t>(it - 1))) {
      stopStatus(stop, result);
      break;
    }
    if (objective.gradientNorm() / nd <= options.gradientTolerance) {
      result.status = TrainStatus::Converged;
      result.message = "the gradient is below the tolerance";
      break;
    }
    memory.direction(grad, dir);
    double slope = dot(grad, dir);
    if (!(slope < 0.0)) {  // not a descent direction: restart from the gradient
      memory.clear();
      for (std::size_t i = 0; i < n; ++i) dir[i] = -grad[i];
      slope = dot(grad, dir);
    }
    // First step of a fresh memory: length 1 in weight space.
    const double step0 = memory.empty() ? 1.0 / std::sqrt(std::max(1e-300, dot(dir, dir))) : 1.0;
    const SearchOutcome outcome = lineSearch(step0, slope);
    const bool accepted = outcome == SearchOutcome::Accepted;
    if (outcome == SearchOutcome::OutOfTime) {
      result.status = stop.reason() == core::StopReason::Cancelled ? TrainStatus::Cancelled : TrainStatus::Deadline;
      result.message = "the time budget ran out in a line search; the best weights so far are returned";
      break;
    }
    if (!accepted && dropWarmStart && dropWarmStart()) {
      // Warm-started solves err (within the tolerance) differently from point to point, which
      // can mislead the line search near the optimum: from here on every solve starts cold, and
      // this iteration is redone from an exact-as-cold evaluation at theta.
      bool again = true;
      f = objective(theta, grad, again);
      ++result.evaluations;
      if (again && std::isfinite(f)) {
        memory.clear();
        --it;
        continue;
      }
    }
    if (!accepted && !memory.empty()) {
      // The memory's direction gained nothing (its curvature pairs can come from inexact
      // gradients and shrink the step to nothing): once per accepted step, the iteration is
      // redone from the gradient with a fresh memory before the search gives up.
      memory.clear();
      --it;
      continue;
    }
    if (!accepted) {
      result.status = TrainStatus::LineSearchFailed;
      result.message = "no step along the search direction raised the likelihood";
      break;
    }
    for (std::size_t i = 0; i < n; ++i) {
      sStep[i] = trial[i] - theta[i];
      yStep[i] = trialGrad[i] - grad[i];
    }
    objective.toTheta(trial, thetaNew);
    double stepNorm = 0.0;  // in weight space
    for (std::size_t i = 0; i < n; ++i) stepNorm += (thetaNew[i] - result.theta[i]) * (thetaNew[i] - result.theta[i]);
    memory.push(sStep, yStep);
    const double fOld = f;
    theta.swap(trial);
    grad.swap(trialGrad);
    f = fNew;
    objective.lastGain = fOld - f;
    result.theta = thetaNew;
    result.logLikelihood = plain(thetaNew, f);
    result.history.push_back({it, result.logLikelihood, objective.gradientNorm(), std::sqrt(stepNorm), result.evaluations, elapsed()});
    if (options.onIteration) options.onIteration(it, result.logLikelihood, objective.gradientNorm(), std::sqrt(stepNorm));
    if (std::abs(fOld - f) <= options.tolerance * (1.0 + std::abs(f))) {
      result.status = TrainStatus::Converged;
      result.message = "the likelihood changed by less than the tolerance";
      break;
    }
  }
  // The reported likelihood at the configured tolerance (the last evaluations may have been looser).
  if (options.adaptiveTolerance && objective.solver.tolerance > options.solver.tolerance &&
      result.status != TrainStatus::Deadline && result.status != TrainStatus::Cancelled) {
    const double ll = objective.exactLikelihood(result.theta);
    ++result.evaluations;
    if (!std::isnan(ll)) {
      result.logLikelihood = ll;
      result.history.back().logLikelihood = ll;
    }
  }
  return result;
}

}  // namespace latnav::learn
