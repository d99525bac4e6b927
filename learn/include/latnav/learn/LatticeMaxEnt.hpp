#pragma once
//! Maximum-entropy IOC on the planner's own lattice (issue 23): the states are the lattice's
//! (x, y, heading bin), the actions the profile's motion primitives, so what is learned is what
//! is planned. The grid learner (MaxEntIoc.hpp) stays as the paper's method and the reference.
//!
//! Model. Taking action a (a primitive from heading h) from cell (x, y) costs
//!
//!     C(s, a) = sum_k (l_k / r) c(cell_k) + f_turn * in-place turn(a) + sum_j exp(eta_j) psi_j(a)
//!
//! with c(cell) = c_min + exp(theta^T phi(cell)) the grid model's cell cost per cell length,
//! l_k the primitive's length in its k-th centre-line cell [m] (the planner's Integral cost
//! mode), r the resolution, f_turn > 0 a floor on turning in place [nats/rad], and the learned
//! per-primitive terms psi(a) >= 0 (kPrimitiveTerms of them, parameters after the cell features):
//!
//!     length         cells driven (l / r)                    exp(eta) in nats per cell length
//!     turn           heading change while driving [rad]      nats per rad
//!     turn_in_place  heading change standing still [rad]     nats per rad
//!     reverse        cells driven backwards                  nats per cell length
//!
//! so the reward can say "prefer gentle arcs", "avoid reversing", "turn in place rarely". The
//! terms are positive (exp), like the cell costs, so every weight the optimiser can reach gives a
//! well-posed model when the floors alone do: sum over the actions of any state of exp(-floor
//! cost) < 1 (floorRowSum; checked when a demonstration is made). An action is valid where the
//! planner's is: inside the map, no lethal cell under the swept footprint.
//!
//! P(path) = exp(-cost(path)) / Z(start) over the action sequences from the start state to the
//! goal cell (any heading; absorbing). W = -log Z solves W(goal) = 0,
//! W(s) = -log sum_a exp(-(C(s, a) + W(s'))). Solved as the grid learner does: the hard values B
//! by Dijkstra over the lattice backwards from the goal; then y = exp(B - W) solves a linear
//! system with coefficients exp(B(s) - B(s') - C(s, a)) <= 1 by Gauss-Seidel passes over the
//! states in order of B from y = 1 (monotone from below); the expected visits from the start by
//! the transposed system in the reverse order. LL = W(start) - cost(demonstration); its gradient
//! is the expected minus the demonstrated counts of dC/dparameter (exact, no sampling). Training
//! warm-starts each demonstration from its last evaluation (LatticeWarmStart) and evaluates the
//! demonstrations in parallel.
//!
//! Demonstrations become lattice action chains by projecting the trajectory onto the primitives:
//! the cheapest chain from the start cell (heading bin nearest the first pose's heading) to the
//! goal cell among those whose centre cells stay within a band around the trajectory, the cost
//! per cell length growing with the squared distance to it, plus the end heading's squared
//! difference to the trajectory's. The fit (modified Hausdorff distance between the chain and the
//! trajectory, and the largest distance) is reported; past a bound the demonstration is rejected
//! with a message naming it and the bound.
//!
//!   auto demo = makeLatticeDemonstration("d1", trajectory, stack, lethal, primitives, footprint).value();
//!   LatticeWorkspace ws;
//!   auto eval = evaluateLatticeDemonstration(params, demo, ws, {}, {}, &gradient);
//!   auto result = trainLatticeMaxEnt({demo}, params0, {}, {}, StopCondition::afterSeconds(30));
#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "latnav/core/Expected.hpp"
#include "latnav/core/Grid.hpp"
#include "latnav/core/Polygon.hpp"
#include "latnav/core/RadixHeap.hpp"
#include "latnav/core/StopCondition.hpp"
#include "latnav/core/Trajectory.hpp"
#include "latnav/learn/Behaviour.hpp"
#include "latnav/learn/Demonstration.hpp"
#include "latnav/learn/HeadingFeatures.hpp"
#include "latnav/learn/MaxEntIoc.hpp"
#include "latnav/perception/FeatureStack.hpp"
#include "latnav/primitives/MotionPrimitiveSet.hpp"

namespace latnav::lattice {
class LatticeEnvironment;
}

namespace latnav::learn {

inline constexpr std::size_t kPrimitiveTerms = 4;
//! "length", "turn", "turn_in_place", "reverse" (the behaviour YAML's keys).
const char* primitiveTermName(std::size_t term);
//! The unit of exp(eta_j): "nats per cell length" or "nats per rad".
const char* primitiveTermUnit(std::size_t term);

//! psi(p) of a primitive (see the file comment), on a lattice of resolution r [m].
std::array<double, kPrimitiveTerms> primitiveMeasures(const primitives::MotionPrimitive& p, double resolution_m);

//! The part of a primitive's cost that does not depend on the map: f_turn x its in-place turn +
//! sum_j terms[j] psi_j (terms: the exp(eta_j), in primitiveTermName order) [nats].
double primitiveFixedCost(const std::array<double, kPrimitiveTerms>& measures, const double* terms,
                          double minTurnInPlaceCost);

struct LatticeModelOptions {
  double minStepCost = kMinStepCost;  //!< c_min: the cheapest cell's cost per cell length [nats]
  double minTurnInPlaceCost = 4.0;    //!< f_turn [nats/rad]
  //! Heading-dependent features (HeadingFeatures.hpp): with them a centre cell crossed in heading
  //! bin b costs c_min + exp(theta^T phi(cell)) + sum_f exp(eta_H,f) psi_f(cell, b) per cell
  //! length, eta_H the parameters after the primitive terms: positive terms outside the exponent,
  //! like the primitive terms, so their leverage does not depend on how small exp(theta^T phi) is.
  std::vector<HeadingFeatureSpec> headingFeatures;
};

//! The largest over headings of sum_a exp(-(floor cost of a)) with every cell at c_min and every
//! learned term 0: below 1 the soft values are finite for every parameter vector.
double floorRowSum(const primitives::MotionPrimitiveSet& primitives, const LatticeModelOptions& model);

struct LatticeProjectionOptions {
  double band_m = 0.0;          //!< centre cells stay within this of the trajectory (0: 3 cells)
  double maxFitError_m = 0.0;   //!< reject past this modified Hausdorff distance (0: 1.5 cells)
  double headingWeight = 1.0;   //!< per rad^2 of end-heading difference, against 1 per cell length at distance = band
};

//! A demonstration as a chain of lattice actions on its feature stack.
struct LatticeDemonstration {
  Demonstration grid;  //!< the name, the stack, the passable cells (and the grid path, for the grid learner)
  std::shared_ptr<const lattice::LatticeEnvironment> env;  //!< the primitives over the passable cells
  struct Step {
    int x = 0, y = 0;           //!< source cell
    std::uint32_t action = 0;   //!< index into env->actions() (its start heading is the state's)
  };
  std::vector<Step> steps;      //!< start state .. the action that reaches the goal cell
  //! The model's heading features on the stack (nullptr: none).
  std::shared_ptr<const HeadingFeatures> heading;
  //! env->actionValidity(), computed once by the projection (nullptr: evaluations ask the
  //! environment's cost function per action instead).
  std::shared_ptr<const std::vector<std::uint64_t>> validity;
  int goalX = 0, goalY = 0;
  double fitMhd_m = 0.0;        //!< modified Hausdorff distance, chain vs trajectory
  double fitMax_m = 0.0;        //!< largest distance of a chain pose to the trajectory
  int startHeading() const;
  //! The chain's poses (world frame), for pictures and the fit.
  std::vector<core::Pose2> poses() const;
};

//! Validates the trajectory as makeDemonstration does (`lethal`, `gridOptions`), builds the lattice
//! over its passable cells with `primitives` (the stack's resolution) and `footprint` (fewer than
//! 3 points: a point), and projects it (see the file comment). Errors name the demonstration:
//! those of makeDemonstration; primitives on another resolution; floors that are not well posed;
//! no chain within the band; a fit past the bound.
core::Expected<LatticeDemonstration> makeLatticeDemonstration(
    std::string name, const core::Trajectory& trajectory, std::shared_ptr<const perception::FeatureStack> stack,
    const core::Grid<std::uint8_t>& lethal, primitives::MotionPrimitiveSetPtr primitives,
    const core::Polygon& footprint, const LatticeProjectionOptions& options = {},
    const LatticeModelOptions& model = {}, const DemonstrationOptions& gridOptions = {});

//! The projection alone, for a demonstration already validated on its grid (the trajectory it was
//! made from). The same errors but makeDemonstration's.
core::Expected<LatticeDemonstration> projectDemonstration(Demonstration grid, const core::Trajectory& trajectory,
                                                          primitives::MotionPrimitiveSetPtr primitives,
                                                          const core::Polygon& footprint,
                                                          const LatticeProjectionOptions& options = {},
                                                          const LatticeModelOptions& model = {});

//! Scratch for one lattice, reused between evaluations.
struct LatticeWorkspace {
  std::vector<double> expU;       //!< exp(theta^T phi) per cell; 0 where clamped
  std::vector<double> cellCost;   //!< c per cell
  std::vector<double> cellCostH;  //!< with heading features: c per (bin, cell)
  std::vector<double> fixedCost;  //!< per action: its cost's part that does not depend on the map
  std::vector<std::array<double, kPrimitiveTerms>> measures;  //!< per action: psi (primitiveMeasures)
  //! Per centre-line entry of the environment's actions: its length in cell lengths, and its cell's
  //! offset from the source cell in cellCost (cellCostH: plus its travel bin's plane).
  std::vector<double> centerWeight;
  std::vector<std::ptrdiff_t> centerOffset;
  std::vector<double> hard;       //!< B per state ((h * H + y) * W + x), up to the bound
  std::vector<double> fromStart;  //!< F per state: the hard cost from the start, within the bound
  std::vector<double> value;      //!< W per state solved for (+inf: left out or out of reach)
  std::vector<double> visits;     //!< D per state: expected visits from the start
  std::vector<double> cellEntries;  //!< expected cell lengths entered per cell (gradient)
  std::vector<std::uint32_t> order, rank;
  std::vector<std::uint32_t> rowBegin, edgeTo, edgeFrom, edgeIndex;
  std::vector<std::uint32_t> byValue;  //!< ranks sorted by the new W (the warm start's order)
  std::vector<double> coef, scaled, flow;
  std::vector<double> acc;  //!< forward passes: G(s) coef pushed to each target, taken in its turn
  std::vector<double> potential;  //!< per rank: the reference potential P (B cold, the earlier W warm)
  core::RadixHeap<std::uint32_t> heap;
};

struct LatticeEvaluation {
  double logLikelihood = 0.0;  //!< W(start) - cost(chain)
  double pathCost = 0.0;
  double softValue = 0.0;
  double absorbed = 0.0;       //!< mass reaching the goal (1 when converged)
  int backwardSweeps = 0, forwardSweeps = 0;
  std::size_t states = 0;      //!< states solved for (within the bound; see evaluateLatticeDemonstration)
  bool warm = false;           //!< solved from a warm start (LatticeWarmStart)
  SolveStatus status = SolveStatus::Converged;
};

//! What a warm-started evaluation of the same demonstration reuses (training): the states the
//! last evaluation solved for, by increasing W, with their W and expected visits D.
struct LatticeWarmStart {
  std::vector<std::uint32_t> states;
  std::vector<double> value, visits;
  int age = 0;  //!< warm evaluations since the last cold one
  void clear() {
    states.clear();
    value.clear();
    visits.clear();
    age = 0;
  }
};

//! Parameter count: the stack's features, then kPrimitiveTerms, then the model's heading features.
std::size_t latticeParameterCount(const perception::FeatureStack& stack, const LatticeModelOptions& model = {});

//! LL of one demonstration under `params` and (when given, sized like params) its gradient ADDED
//! to *gradient. Leaves W and D in ws. Solves for the states whose hard cost from the start
//! through them to the goal is within 30 nats of the demonstration's cost (solver.wholeMap: every
//! state reachable from the start); solver.maxSweeps, tolerance, scaledLimit and deadline apply
//! as for the grid learner (no log-space fallback: y past scaledLimit is NotConverged).
//! `warm` (optional, per demonstration; empty: none): with an earlier evaluation's states, W and
//! D (as left there by this function), the evaluation solves for the same states, with that W
//! as the reference potential and order and that D as the forward passes' start: no Dijkstra
//! searches (the passes take about as many sweeps as cold ones: what is left travels against
//! the order); the same answer on those states to the tolerance (the passes contract from any
//! start, not monotonically). Every
//! kWarmRefresh-th evaluation, a start not among those states, or a y that leaves
//! [1/scaledLimit, scaledLimit] is evaluated cold instead, so the states track the parameters.
//! It is set to this evaluation's states, W and D (cleared when the evaluation fails).
LatticeEvaluation evaluateLatticeDemonstration(const std::vector<double>& params, const LatticeDemonstration& demo,
                                               LatticeWorkspace& ws, const LatticeModelOptions& model = {},
                                               const SolverOptions& solver = {}, std::vector<double>* gradient = nullptr,
                                               LatticeWarmStart* warm = nullptr);
//! Warm evaluations between two cold ones (see evaluateLatticeDemonstration).
constexpr int kWarmRefresh = 4;

//! How much of each heading feature a demonstration's chain crosses and how much the model
//! expects under `params` (sum over the centre cells of psi times cell lengths): equal values
//! mean the feature's term gets no gradient from this demonstration, whatever its size, because
//! the rest of the model already explains it. NaN where the model is not solved (see status).
struct HeadingFeatureUse {
  std::vector<double> demonstrated, expected;  //!< per heading feature of the model [cell lengths]
  SolveStatus status = SolveStatus::Converged;
};
HeadingFeatureUse headingFeatureUse(const std::vector<double>& params, const LatticeDemonstration& demo,
                                    LatticeWorkspace& ws, const LatticeModelOptions& model = {},
                                    const SolverOptions& solver = {});

//! Expected visits per cell (summed over headings) of the last evaluation in ws, for heat maps.
core::Grid<float> latticeVisitationGrid(const LatticeWorkspace& ws, const core::GridGeometry& geometry);

//! Trains [theta; eta] with the grid learner's optimiser (L-BFGS, line search, time budget,
//! whitened cell features). Errors: no demonstrations; differing feature sets; a params0 of the
//! wrong size or not finite.
core::Expected<TrainResult> trainLatticeMaxEnt(const std::vector<LatticeDemonstration>& demos,
                                               const std::vector<double>& params0, const LatticeModelOptions& model,
                                               const TrainOptions& options, core::StopCondition stop);

//! The behaviour a lattice training's parameters [theta; eta; eta_H] make: model lattice, the
//! cell weights, the primitive terms exp(eta_j), the model's floor and heading features with
//! their terms exp(eta_H). No training record.
Behaviour latticeBehaviour(std::string name, const perception::FeatureSet& featureSet, const std::vector<double>& params,
                           const LatticeModelOptions& model);

}  // namespace latnav::learn
