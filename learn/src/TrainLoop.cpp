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

  // Minimise F = -LL + l2/2 |theta|^2.
  // Inexact evaluations while far from the optimum: the solver's tolerance follows the last
  // iteration's gain (its error in the total LL stays about 1/50 of that gain), down to the
  // configured tolerance near convergence.
  double lastGain = 0.0;  // the first evaluation (the initial likelihood reported) is exact
  // The search runs in coordinates z, theta = T z (whitened features, or T = I).
  const auto ni = static_cast<Eigen::Index>(n);
  std::vector<double> thetaAt(n), gradTheta(n);
  const auto toTheta = [&](const std::vector<double>& z, std::vector<double>& th) {
    Eigen::Map<Eigen::VectorXd>(th.data(), ni).noalias() = transform * Eigen::Map<const Eigen::VectorXd>(z.data(), ni);
  };
  auto objective = [&](const std::vector<double>& z, std::vector<double>& grad, bool& ok) {
    if (options.adaptiveTolerance)
      solver.tolerance = std::clamp(0.01 * lastGain / nd, options.solver.tolerance, std::max(options.solver.tolerance, 1e-4));
    toTheta(z, thetaAt);
    const Objective o = evaluate(thetaAt, solver, &gradTheta);
    ok = o.converged;
    double f = -o.logLikelihood + 0.5 * options.l2 * dot(thetaAt, thetaAt);
    for (std::size_t i = 0; i < n; ++i) gradTheta[i] = -gradTheta[i] + options.l2 * thetaAt[i];
    // dF/dz = T^T dF/dtheta (T is symmetric).
    Eigen::Map<Eigen::VectorXd>(grad.data(), ni).noalias() =
        transform.transpose() * Eigen::Map<const Eigen::VectorXd>(gradTheta.data(), ni);
    return f;
  };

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
  result.history.push_back({0, result.logLikelihood, infNorm(gradTheta), 0.0, 1, elapsed()});

  // L-BFGS memory: a ring of the last M steps, allocated once (no allocation per iteration).
  const std::size_t memory = static_cast<std::size_t>(std::max(1, options.lbfgsMemory));
  std::vector<std::vector<double>> sMem(memory, std::vector<double>(n)), yMem(memory, std::vector<double>(n));
  std::vector<double> rho(memory), alpha(memory), sStep(n), yStep(n);
  std::size_t stored = 0, next = 0;  // entries in the ring; slot of the next one
  const auto slot = [&](std::size_t j) { return (next + memory - stored + j) % memory; };  // j = 0: oldest
  result.history.reserve(static_cast<std::size_t>(std::max(0, options.maxIterations)) + 1);
  result.status = TrainStatus::MaxIterations;
  result.message = "the iteration limit was reached";
  for (int it = 1; it <= options.maxIterations; ++it) {
    if (stop.shouldStop(static_cast<std::uint64_t>(it - 1))) {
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
      break;
    }
    if (infNorm(gradTheta) / nd <= options.gradientTolerance) {
      result.status = TrainStatus::Converged;
      result.message = "the gradient is below the tolerance";
      break;
    }
    // L-BFGS direction (two-loop recursion).
    for (std::size_t i = 0; i < n; ++i) dir[i] = -grad[i];
    for (std::size_t j = stored; j-- > 0;) {
      const std::size_t q = slot(j);
      alpha[q] = rho[q] * dot(sMem[q], dir);
      for (std::size_t i = 0; i < n; ++i) dir[i] -= alpha[q] * yMem[q][i];
    }
    if (stored > 0) {
      const std::size_t q = slot(stored - 1);
      const double gamma = dot(sMem[q], yMem[q]) / dot(yMem[q], yMem[q]);
      for (auto& d : dir) d *= gamma;
    }
    for (std::size_t j = 0; j < stored; ++j) {
      const std::size_t q = slot(j);
      const double beta = rho[q] * dot(yMem[q], dir);
      for (std::size_t i = 0; i < n; ++i) dir[i] += sMem[q][i] * (alpha[q] - beta);
    }
    double slope = dot(grad, dir);
    if (!(slope < 0.0)) {  // not a descent direction: restart from the gradient
      stored = 0;
      for (std::size_t i = 0; i < n; ++i) dir[i] = -grad[i];
      slope = dot(grad, dir);
    }
    // First step of a fresh memory: length 1 in weight space.
    double step = stored == 0 ? 1.0 / std::sqrt(std::max(1e-300, dot(dir, dir))) : 1.0;
    bool accepted = false;
    double fNew = f;
    bool outOfTime = false;
    const double dirNorm = infNorm(dir);
    for (int ls = 0; ls < 40 && step * dirNorm > kSmallestStep; ++ls) {
      for (std::size_t i = 0; i < n; ++i) trial[i] = theta[i] + step * dir[i];
      bool trialOk = true;
      fNew = objective(trial, trialGrad, trialOk);
      ++result.evaluations;
      if (trialOk && std::isfinite(fNew) && fNew <= f + 1e-4 * step * slope) {
        accepted = true;
        break;
      }
      if (stop.checkNow()) {
        outOfTime = true;
        break;
      }
      step *= 0.5;
    }
    if (outOfTime) {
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
        stored = 0;
        --it;
        continue;
      }
    }
    if (!accepted && stored > 0) {
      // The memory's direction gained nothing (its curvature pairs can come from inexact
      // gradients and shrink the step to nothing): once per accepted step, the iteration is
      // redone from the gradient with a fresh memory before the search gives up.
      stored = 0;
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
    toTheta(trial, thetaNew);
    double stepNorm = 0.0;  // in weight space
    for (std::size_t i = 0; i < n; ++i) stepNorm += (thetaNew[i] - result.theta[i]) * (thetaNew[i] - result.theta[i]);
    const double sy = dot(sStep, yStep);
    if (sy > 1e-12 * std::sqrt(dot(sStep, sStep) * dot(yStep, yStep))) {
      sMem[next].swap(sStep);
      yMem[next].swap(yStep);
      rho[next] = 1.0 / sy;
      next = (next + 1) % memory;
      stored = std::min(stored + 1, memory);
    }
    const double fOld = f;
    theta.swap(trial);
    grad.swap(trialGrad);
    f = fNew;
    lastGain = fOld - f;
    result.theta = thetaNew;
    result.logLikelihood = plain(thetaNew, f);
    result.history.push_back({it, result.logLikelihood, infNorm(gradTheta), std::sqrt(stepNorm), result.evaluations, elapsed()});
    if (options.onIteration) options.onIteration(it, result.logLikelihood, infNorm(gradTheta), std::sqrt(stepNorm));
    if (std::abs(fOld - f) <= options.tolerance * (1.0 + std::abs(f))) {
      result.status = TrainStatus::Converged;
      result.message = "the likelihood changed by less than the tolerance";
      break;
    }
  }
  // The reported likelihood at the configured tolerance (the last evaluations may have been looser).
  if (options.adaptiveTolerance && solver.tolerance > options.solver.tolerance &&
      result.status != TrainStatus::Deadline && result.status != TrainStatus::Cancelled) {
    solver.tolerance = options.solver.tolerance;
    const Objective o = evaluate(result.theta, solver, nullptr);
    ++result.evaluations;
    if (o.converged) {
      result.logLikelihood = o.logLikelihood;
      result.history.back().logLikelihood = o.logLikelihood;
    }
  }
  return result;
}

}  // namespace latnav::learn
