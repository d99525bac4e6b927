#pragma once
//! Maximum-entropy inverse optimal control on 8-connected grids (Ziebart et al. 2008; Wigness et
//! al. §3.1; ../shared/DESIGN.md, "MaxEnt IOC").
//!
//! Model. A cell s with feature vector phi(s) costs, per cell length of travel,
//!
//!     c(s) = c_min + exp(theta^T phi(s)),      c_min = kMinStepCost = 3,
//!
//! and a step from s to a neighbour s' costs l * c(s'), l = 1 (straight) or sqrt 2 (diagonal), the
//! planner's integral cost mode. The reward is R = -c. A path from the start to the goal has
//! probability P(path) = exp(-cost(path)) / Z(start); lethal cells are never entered, the goal is
//! absorbing. The soft cost-to-go W(s) = -log Z(s) solves W(goal) = 0 and
//!
//!     W(s) = -log sum_{s'} exp(-(l c(s') + W(s'))),
//!
//! Why this parameterisation: the undiscounted soft Bellman equation on an 8-connected grid has a
//! finite solution for every map only if 4 exp(-c) + 4 exp(-sqrt 2 c) < 1 for the cheapest cell,
//! i.e. c > 1.78, and it converges ever more slowly near that limit. A linear reward would need a
//! constraint on theta that the paper's random start [-5, 5] breaks; with c_min = 3 (4 e^-3 +
//! 4 e^-4.24 = 0.26) every theta the optimiser can reach, however wild, gives a well-posed model,
//! and the iterations converge fast (c_min = 2, 4 e^-2 + 4 e^-2.83 = 0.78, needed 2-3 times the
//! passes on the benchmark's 400 x 400 site),
//! and exp(theta^T phi) keeps the learned part positive and scale-free (weights add in log-cost).
//! The log-likelihood is not concave in theta; the optimiser's line search keeps every accepted
//! step an ascent step.
//!
//! Solving, in three steps, none with an exp or a log per neighbour per iteration:
//!  1. the hard (min-plus) cost-to-go B by raster sweeps in the four diagonal orders until
//!     nothing changes (fast sweeping); B >= W;
//!  2. with y = exp(B - W) the soft Bellman equation is linear, y(s) = sum_n a(s, n) y(n),
//!     a(s, n) = exp(B(s) - B(n) - l c(n)) <= 1, y(goal) = 1: Gauss-Seidel passes over the cells
//!     sorted by B (a radix sort), from y = 1 (a lower bound, so the iterates grow monotonically
//!     to the solution; they are exactly the log-space Gauss-Seidel iterates), until W changes by
//!     less than the tolerance in a pass. Information flows along the order in one pass; only
//!     the policy's uphill moves need further passes. When y would overflow (soft corrections
//!     beyond ~690 nats, very large maps), the passes run in log space instead (log-sum-exp
//!     shifted by the neighbourhood's minimum, then the same ordered passes);
//!  3. the expected visits D from the start: D = G y with G solving the transposed system, by
//!     passes in order of decreasing B (mass flows mostly downhill), until D changes by less
//!     than the tolerance; the mass absorbed at the goal is then 1.
//! For a demonstration only the cells s with F(s) + B(s) (F: the hard cost from the start) at
//! most 30 nats above the start's and the demonstration cells' are solved for
//! (SolverOptions::wholeMap): paths through the others weigh ~exp(-30) relative to Z(start).
//! A pass limit or deadline that is reached is reported (status NotConverged / Aborted, LL NaN),
//! never silently used. Unreachable cells keep W = +inf and are never entered.
//!
//! Log-likelihood of a demonstration path: LL = W(start) - cost(path) <= 0. Its gradient:
//!
//!     dLL/dtheta = sum_s (E[l-weighted entries of s] - l-weighted entries of s on the path) * exp(theta^T phi(s)) phi(s),
//!
//! expected minus empirical counts, both weighted by step length like the costs.
//!
//!   IocWorkspace ws;
//!   auto eval = evaluateDemonstration(theta, demo, ws, {}, &gradient);   // LL and gradient
//!   auto result = trainMaxEnt(demos, theta0, {}, StopCondition::afterSeconds(30));
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include "latnav/core/Expected.hpp"
#include "latnav/core/Grid.hpp"
#include "latnav/core/StopCondition.hpp"
#include "latnav/learn/Demonstration.hpp"

namespace latnav::learn {

//! c_min: the cost per cell length of the cheapest cell (see the file comment).
inline constexpr double kMinStepCost = 3.0;  // NOLINT: see the file comment
//! theta^T phi is clamped at this value in the model (exp(20) = 4.9e8 per cell: impassable in
//! practice), by the learner and the reward layer alike; the gradient is 0 where it clamps.
inline constexpr double kMaxExponent = 20.0;

//! u = theta^T phi of one cell's features (n of them).
inline double rewardExponent(const double* theta, const float* phi, std::size_t n) {
  double u = 0.0;
  for (std::size_t f = 0; f < n; ++f) u += theta[f] * static_cast<double>(phi[f]);
  return u;
}
//! The learned part of a cell's cost, exp(u) with u clamped at kMaxExponent.
inline double learnedCostPart(double u) { return std::exp(std::min(u, kMaxExponent)); }
//! The model's cost of a cell per cell length, c = c_min + exp(u): the one formula every learner,
//! the reward layer and the reports use (the grid solver's vectorised copy is checked against it).
inline double modelCellCost(double u, double minStepCost = kMinStepCost) { return minStepCost + learnedCostPart(u); }

struct SolverOptions {
  double tolerance = 1e-8;    //!< largest change of W in a pass [nats]; forward: of the expected visits
  int maxSweeps = 4000;       //!< per pass (backward, forward); reaching it is reported
  //! y = exp(B - W) above this switches to log-space passes (then B := W): ~ exp(668) by default.
  double scaledLimit = 1e290;
  bool logSpace = false;      //!< iterate in log space (what very large maps fall back to), e.g. to compare
  //! Over-relaxation (SOR) of the linear passes, backward and forward, once near the fixed point:
  //! 1 = plain Gauss-Seidel (the default); 0 = omega from the residual's decay rate; a value in
  //! (1, 2) = that omega. Safeguarded (back to omega = 1 for the rest of the solve when the
  //! residual grows), same fixed point and stopping rule. It does not pay: SOR's overshoot
  //! compounds along the chains of downhill reads, and on the 400 x 400 benchmark every omega
  //! tried needed more passes than plain Gauss-Seidel (see MaxEntSolver.cpp, Relaxation).
  double relaxation = 1.0;
  //! evaluateDemonstration solves only for the cells s whose hard cost through them (from the
  //! start to s, then to the goal) is within 30 nats of the largest among the start and the
  //! demonstration's cells (paths through the others weigh ~exp(-30) in the likelihood; they are
  //! left out like impassable cells); true: every reachable cell, e.g. to compare.
  bool wholeMap = false;
  //! Evaluations stop (status Aborted) once this passes: training keeps its time budget.
  core::StopCondition::Clock::time_point deadline = core::StopCondition::Clock::time_point::max();
};

enum class SolveStatus { Converged, NotConverged, Unreachable, Aborted };
const char* toString(SolveStatus s);

//! Scratch for one grid: sized on first use and reused, so evaluations allocate nothing once warm.
//! Padded by one impassable cell on every side.
struct IocWorkspace {
  int width = 0, height = 0;  //!< of the unpadded grid
  std::vector<double> expU;      //!< exp(theta^T phi) per cell (padded layout); 0 where clamped
  std::vector<double> cost;      //!< c(s) per cell length; +inf impassable
  std::vector<double> value;     //!< W(s)
  std::vector<double> visits;    //!< D(s): expected visits (start counts once)
  std::vector<double> entries;   //!< expected l-weighted entries
  std::vector<double> hard;      //!< B(s): the hard (min-plus) cost-to-go, an upper bound of W
  std::vector<double> through;   //!< F(s) + B(s): the hard cost from the start through s to the goal
  // The linear system in rank space (index = place in `order`; one extra slot that stays 0):
  std::vector<std::uint32_t> rank;           //!< per padded cell: its rank, or order.size()
  std::vector<std::uint32_t> neighbourRank;  //!< 8 per rank
  std::vector<double> coef;                  //!< 8 per rank: exp(B(s) - B(n) - l c(n)), step to neighbour k
  std::vector<double> coefIn;                //!< 8 per rank: the coefficient of the step from neighbour k
  std::vector<double> scaled;                //!< y = exp(B - W) per rank
  std::vector<double> flow;                  //!< G = D / y per rank (forward pass)
  std::vector<std::uint32_t> order, orderScratch;  //!< reachable cells by increasing W
  std::vector<std::uint64_t> keys, keyScratch;
  std::vector<std::size_t> relevant;  //!< the start and the demonstration's cells (padded)
  void resize(int w, int h);
  int paddedWidth() const { return width + 2; }
  std::size_t padded(int x, int y) const {
    return static_cast<std::size_t>(y + 1) * static_cast<std::size_t>(width + 2) + static_cast<std::size_t>(x + 1);
  }
};

struct DemoEvaluation {
  double logLikelihood = 0.0;  //!< W(start) - cost(path)
  double pathCost = 0.0;       //!< cost of the demonstration path [nats]
  double softValue = 0.0;      //!< W(start)
  double absorbed = 0.0;       //!< mass that reached the goal in the forward pass (1 when converged)
  int backwardSweeps = 0, forwardSweeps = 0;
  SolveStatus status = SolveStatus::Converged;
};

//! Per-cell cost c(s) = c_min + exp(theta^T phi(s)) of a stack ([cells] x 1, row-major). Errors:
//! a theta of the wrong size or not finite.
core::Expected<core::Grid<float>> cellCosts(const std::vector<double>& theta, const perception::FeatureStack& stack);

//! LL of one demonstration under theta, and (when `gradient` is given, of size theta) its gradient
//! ADDED to *gradient. Leaves W, D and the expected entries in `ws` (for pictures and sampling).
//! `warmValues` (optional, per demonstration): W of an earlier evaluation of the same
//! demonstration (as left in ws.value; empty: none). When given it replaces the hard sweeps as the
//! reference potential and starting point of the passes (far fewer passes when theta moved
//! little; the same answer to the tolerance), and is set to this evaluation's W (cleared when it
//! fails).
DemoEvaluation evaluateDemonstration(const std::vector<double>& theta, const Demonstration& demo, IocWorkspace& ws,
                                     const SolverOptions& options = {}, std::vector<double>* gradient = nullptr,
                                     std::vector<double>* warmValues = nullptr);

//! Soft values W towards `goal` over `passable` cells with per-cell costs (c per cell length,
//! unpadded, row-major). Fills ws.cost and ws.value; returns the sweeps used, or -1 when the sweep
//! limit was reached.
int solveSoftValues(const std::vector<double>& cellCost, const core::Grid<std::uint8_t>& passable,
                    core::CellIndex goal, IocWorkspace& ws, const SolverOptions& options = {});

//! A path sampled from the model's policy in ws (after evaluateDemonstration or solveSoftValues
//! with the same goal), from start until the goal or maxSteps.
std::vector<core::CellIndex> samplePath(const IocWorkspace& ws, core::CellIndex start, core::CellIndex goal,
                                        std::mt19937_64& rng, std::size_t maxSteps = 1'000'000);

//! The most likely path, i.e. the minimum-cost path on -R = c by Dijkstra over the 8-connected
//! passable cells (steps l c(s')). Empty when the goal cannot be reached.
std::vector<core::CellIndex> mostLikelyPath(const core::Grid<float>& cellCost, const core::Grid<std::uint8_t>& passable,
                                            core::CellIndex start, core::CellIndex goal, double* cost = nullptr);

//! Per-cell expected visits of the last evaluation in ws, unpadded (for heat maps).
core::Grid<float> visitationGrid(const IocWorkspace& ws, const core::GridGeometry& geometry);

// ---------------------------------------------------------------------------------------------
// Training

enum class TrainStatus {
  Converged,      //!< relative LL change or gradient below tolerance
  MaxIterations,  //!< the iteration limit was reached
  Deadline,       //!< the time budget ran out; the best weights so far are returned
  Cancelled,
  LineSearchFailed,  //!< no step along the search direction improved the likelihood
  SolverFailed,      //!< the value iteration did not converge for the initial weights
};
const char* toString(TrainStatus s);

struct TrainOptions {
  int maxIterations = 200;
  double tolerance = 1e-7;        //!< stop when |dLL| <= tolerance * (1 + |LL|) over an iteration
  double gradientTolerance = 1e-6;  //!< or when |gradient| (inf norm) per demonstration is below this
  double l2 = 0.0;                //!< optional ridge penalty l2/2 |theta|^2 on the total LL
  int threads = 1;                //!< demonstrations are evaluated in parallel
  int lbfgsMemory = 8;
  //! The search runs on whitened weights, theta = (M + l2/N I)^(-1/2) z with M the features'
  //! second moment on the demonstrations' maps and N the demonstrated cells: blurred copies of one
  //! map and the bias are strongly correlated, which leaves plain L-BFGS on theta crawling along
  //! narrow valleys (on the 400 x 400 benchmark from random weights: converged after 43 iterations
  //! instead of still rising after 124). Results are reported in theta.
  bool whiten = true;
  SolverOptions solver{};
  //! Looser solver tolerances while far from the optimum (1/100 of the last gain per
  //! demonstration, at most 1e-4), solver.tolerance near convergence.
  bool adaptiveTolerance = true;
  //! Each demonstration's solve starts from its previous evaluation's soft values (warmValues).
  //! Off by default: on the 400 x 400 benchmark from random weights it halves the backward passes
  //! per solve but the line search then stalls (its inexact values differ from point to point).
  bool warmStart = false;
  //! Called after every accepted iteration (progress on the terminal).
  std::function<void(int iteration, double logLikelihood, double gradNorm, double stepNorm)> onIteration;
};

struct TrainIteration {
  int iteration = 0;
  double logLikelihood = 0.0;  //!< total over the demonstrations (without the ridge penalty)
  double gradientNorm = 0.0;   //!< inf norm
  double step = 0.0;           //!< |theta_k - theta_{k-1}|
  int evaluations = 0;         //!< LL evaluations so far
  double seconds = 0.0;        //!< since training started
};

struct TrainResult {
  std::vector<double> theta;  //!< the best weights found
  double logLikelihood = 0.0;  //!< of theta (total)
  double initialLogLikelihood = 0.0;
  std::vector<TrainIteration> history;  //!< iteration 0 is the initial weights
  TrainStatus status = TrainStatus::Converged;
  int evaluations = 0;
  std::string message;  //!< what stopped it, in words
};

//! L-BFGS ascent on the total log-likelihood (on whitened weights, TrainOptions::whiten) with a
//! backtracking (Armijo) line search: every accepted step raises the objective (the likelihood
//! minus the ridge penalty); the best weights so far are returned whatever stops it.
//! Errors: no demonstrations; a theta whose size differs from the demonstrations' features;
//! demonstrations on feature stacks with different feature names.
core::Expected<TrainResult> trainMaxEnt(const std::vector<Demonstration>& demos, const std::vector<double>& theta0,
                                        const TrainOptions& options, core::StopCondition stop);

//! Total LL (and gradient, resized to theta) of a set of demonstrations: one workspace per thread.
struct Objective {
  double logLikelihood = 0.0;
  bool converged = true;
  int worstSweeps = 0;
};
Objective evaluateAll(const std::vector<double>& theta, const std::vector<Demonstration>& demos,
                      std::vector<IocWorkspace>& workspaces, const SolverOptions& options,
                      std::vector<double>* gradient, int threads);

//! theta uniform in [-5, 5] from a seed (the paper's initialisation).
std::vector<double> randomWeights(std::size_t count, std::uint64_t seed, double range = 5.0);

}  // namespace latnav::learn
