#pragma once
// The optimiser both MaxEnt learners share (private to learn/): L-BFGS ascent on a total
// log-likelihood in coordinates z with theta = T z, a backtracking (Armijo) line search, the
// solver's tolerance loosened while far from the optimum, the time budget kept, and the best
// weights so far returned with a status (see trainMaxEnt in MaxEntIoc.hpp).
#include <functional>
#include <vector>

#include <Eigen/Core>

#include "latnav/core/StopCondition.hpp"
#include "latnav/learn/MaxEntIoc.hpp"

namespace latnav::learn {

//! The total LL of the demonstrations at theta under the solver's options, and (when `gradient`
//! is given) its gradient, resized to theta.
using Evaluator = std::function<Objective(const std::vector<double>& theta, const SolverOptions& solver,
                                          std::vector<double>* gradient)>;

//! T = (M + (l2 / N) I)^(-1/2), M the second moment of the demonstrations' features (MaxEntTraining.cpp).
Eigen::MatrixXd whiteningTransform(const std::vector<Demonstration>& demos, double l2);

//! `transform` is T (symmetric; the identity for no whitening); `demoCount` scales the gradient
//! tolerance and the adaptive solver tolerance; `dropWarmStart` (may be empty) is called when a
//! line search fails: it returns true when it turned warm-started solves off, and the iteration
//! is then redone from a cold evaluation.
TrainResult runLbfgsTraining(const std::vector<double>& theta0, const Eigen::MatrixXd& transform, double demoCount,
                             const TrainOptions& options, core::StopCondition stop, const Evaluator& evaluate,
                             const std::function<bool()>& dropWarmStart);

}  // namespace latnav::learn
