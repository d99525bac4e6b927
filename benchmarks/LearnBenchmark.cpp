// MaxEnt IOC speed (issue 5): one log-likelihood-and-gradient evaluation of a 400 x 400
// demonstration with the standard 21-feature set on one core, against a plain reference measured
// in the same run (Jacobi sweeps with scalar std::exp / std::log per cell, to the same tolerance);
// and full training on 12 demonstrations from random weights on 2 threads.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <random>

#include "latnav/lattice/LatticeEnvironment.hpp"
#include "latnav/learn/LatticeMaxEnt.hpp"
#include "latnav/learn/MaxEntIoc.hpp"
#include "latnav/perception/FeatureStack.hpp"
#include "latnav/primitives/PrimitiveGenerator.hpp"

using namespace latnav;

namespace {

core::Grid<std::uint8_t> blobs(const core::GridGeometry& g, std::uint64_t seed, double fraction, double radius) {
  std::mt19937_64 rng(seed);
  core::Grid<float> noise(g, 0.0f);
  std::uniform_real_distribution<float> uni(0.0f, 1.0f);
  for (auto& v : noise.values()) v = uni(rng);
  const auto smooth = perception::gaussianBlur(noise, radius);
  std::vector<float> sorted = smooth.values();
  std::nth_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>((1.0 - fraction) * sorted.size()),
                   sorted.end());
  const float t = sorted[static_cast<std::size_t>((1.0 - fraction) * sorted.size())];
  core::Grid<std::uint8_t> out(g, 0);
  for (std::size_t i = 0; i < g.cellCount(); ++i) out[i] = smooth[i] > t ? 1 : 0;
  return out;
}

struct Fixture {
  std::shared_ptr<const perception::FeatureStack> stack;
  core::Grid<std::uint8_t> lethal;
  std::vector<learn::Demonstration> demos;    //!< minimum-cost paths under theta (a driver without noise)
  std::vector<learn::Demonstration> sampled;  //!< paths sampled from the model with theta (MaxEnt's own assumption)
  std::vector<double> theta;
};

const Fixture& fixture() {
  static const Fixture f = [] {
    Fixture out;
    const core::GridGeometry g{400, 400, 0.25, {0, 0}};
    perception::BinaryMaps maps;
    maps["obstacle"] = blobs(g, 1, 0.05, 6.0);
    maps["road"] = blobs(g, 2, 0.3, 12.0);
    maps["grass"] = blobs(g, 3, 0.4, 8.0);
    maps["avoidance"] = blobs(g, 4, 0.1, 20.0);
    for (std::size_t i = 0; i < g.cellCount(); ++i)
      if (maps["obstacle"][i]) maps["road"][i] = maps["grass"][i] = 0;
    auto set = perception::FeatureSet::load(LATNAV_SOURCE_DIR "/features/standard.yaml").value();
    out.stack = std::make_shared<const perception::FeatureStack>(perception::buildFeatureStack(set, maps).value());
    out.lethal = maps["obstacle"];
    out.theta = learn::randomWeights(out.stack->count(), 3, 1.0);
    const auto costs = learn::cellCosts(out.theta, *out.stack).value();
    core::Grid<std::uint8_t> passable(g, 1);
    for (std::size_t i = 0; i < g.cellCount(); ++i) passable[i] = out.lethal[i] ? 0 : 1;
    std::mt19937_64 rng(9);
    std::uniform_int_distribution<int> u(5, 394);
    while (out.demos.size() < 12) {
      const core::CellIndex s{u(rng), u(rng)}, t{u(rng), u(rng)};
      if (!passable(s.x, s.y) || !passable(t.x, t.y) || std::hypot(s.x - t.x, s.y - t.y) < 250) continue;
      auto path = learn::mostLikelyPath(costs, passable, s, t);
      if (path.empty()) continue;
      auto d = learn::makeDemonstrationFromCells("d" + std::to_string(out.demos.size()), path, out.stack, out.lethal);
      if (d) out.demos.push_back(std::move(*d));
    }
    // The same start/goal pairs, paths drawn from the model's policy: the maximum-likelihood
    // weights are finite (for minimum-cost paths the likelihood rises without bound as the cost
    // scale grows, so training on those never converges).
    std::vector<double> cost(costs.values().begin(), costs.values().end());
    learn::IocWorkspace ws;
    for (const auto& d : out.demos) {
      if (learn::solveSoftValues(cost, passable, d.goal(), ws) < 0) continue;
      auto path = learn::samplePath(ws, d.start(), d.goal(), rng);
      if (!(path.back() == d.goal())) continue;
      auto s = learn::makeDemonstrationFromCells("s" + std::to_string(out.sampled.size()), path, out.stack, out.lethal);
      if (s) out.sampled.push_back(std::move(*s));
    }
    return out;
  }();
  return f;
}

void BM_LikelihoodAndGradient(benchmark::State& state) {
  const auto& f = fixture();
  learn::IocWorkspace ws;
  std::vector<double> grad(f.theta.size());
  learn::DemoEvaluation ev;
  for (auto _ : state) {
    std::fill(grad.begin(), grad.end(), 0.0);
    ev = learn::evaluateDemonstration(f.theta, f.demos[0], ws, {}, &grad);
    benchmark::DoNotOptimize(grad.data());
  }
  state.counters["backward_sweeps"] = ev.backwardSweeps;
  state.counters["forward_sweeps"] = ev.forwardSweeps;
  state.counters["cells"] = 160000;
  state.counters["ll"] = ev.logLikelihood;
  state.counters["grad0"] = grad[0];
  state.counters["converged"] = ev.status == learn::SolveStatus::Converged;
}
BENCHMARK(BM_LikelihoodAndGradient)->Unit(benchmark::kMillisecond)->MinTime(2.0);

// The fixture's first demonstration on the lattice of a generated set (0.25 m, turning radius
// 0.6 m, the IOC profile's): the differential-drive set (144 primitives) or the forward-only car
// set (96).
const learn::LatticeDemonstration& latticeDemo(primitives::DriveModel model) {
  const auto make = [](primitives::DriveModel m) {
    const auto& f = fixture();
    primitives::GeneratorParams gp;
    gp.resolution_m = 0.25;
    gp.turningRadius_m = 0.6;
    gp.model = m;
    auto set = std::make_shared<const primitives::MotionPrimitiveSet>(primitives::generatePrimitives(gp).value());
    const auto traj = learn::cellsToTrajectory(f.demos[0].cells, f.stack->geometry());
    return learn::makeLatticeDemonstration("d0", traj, f.stack, f.lethal, set, {}).value();
  };
  static const auto diff = make(primitives::DriveModel::Differential);
  static const auto car = make(primitives::DriveModel::CarForward);
  return model == primitives::DriveModel::Differential ? diff : car;
}

// The lattice learner (issue 23) on the same demonstration: 400 x 400 cells x 16 headings with a
// generated differential-drive set (0.25 m, turning radius 0.6 m, the IOC profile's) and the
// same 21 features plus 4 primitive terms. Reference in the same run: BM_LikelihoodAndGradient.
void BM_LatticeLikelihoodAndGradient(benchmark::State& state) {
  const auto& f = fixture();
  // state.range(0): 0 the differential-drive set (144 primitives), 1 the forward-only car set
  // (96; the target names a 64-primitive set).
  const auto& demo =
      latticeDemo(state.range(0) == 0 ? primitives::DriveModel::Differential : primitives::DriveModel::CarForward);
  learn::LatticeWorkspace ws;
  std::vector<double> params(f.theta);
  params.resize(f.theta.size() + learn::kPrimitiveTerms, 0.0);
  std::vector<double> grad(params.size());
  learn::LatticeEvaluation ev;
  for (auto _ : state) {
    std::fill(grad.begin(), grad.end(), 0.0);
    ev = learn::evaluateLatticeDemonstration(params, demo, ws, {}, {}, &grad);
    benchmark::DoNotOptimize(grad.data());
  }
  state.counters["primitives"] = static_cast<double>(demo.env->primitives().size());
  state.counters["states_solved"] = static_cast<double>(ev.states);
  state.counters["backward_sweeps"] = ev.backwardSweeps;
  state.counters["forward_sweeps"] = ev.forwardSweeps;
  state.counters["ll"] = ev.logLikelihood;
  state.counters["converged"] = ev.status == learn::SolveStatus::Converged;
}
BENCHMARK(BM_LatticeLikelihoodAndGradient)->Unit(benchmark::kMillisecond)->MinTime(2.0)->Arg(0)->Arg(1);

// The same evaluation warm-started (LatticeWarmStart), as in training: the parameters move by a
// small step (1e-3 on every weight, alternating sign) between evaluations, so each one starts
// from its predecessor's states, W and D; every kWarmRefresh + 1-th evaluation is cold.
void BM_LatticeLikelihoodAndGradientWarm(benchmark::State& state) {
  const auto& f = fixture();
  const auto& demo = latticeDemo(primitives::DriveModel::Differential);
  learn::LatticeWorkspace ws;
  learn::LatticeWarmStart warm;
  std::vector<double> params(f.theta);
  params.resize(f.theta.size() + learn::kPrimitiveTerms, 0.0);
  std::vector<double> grad(params.size());
  learn::LatticeEvaluation ev;
  ev = learn::evaluateLatticeDemonstration(params, demo, ws, {}, {}, &grad, &warm);
  double sign = 1.0, warmCount = 0.0, sweeps = 0.0, evaluations = 0.0;
  for (auto _ : state) {
    for (double& p : params) p += sign * 1e-3;
    sign = -sign;
    std::fill(grad.begin(), grad.end(), 0.0);
    ev = learn::evaluateLatticeDemonstration(params, demo, ws, {}, {}, &grad, &warm);
    warmCount += ev.warm ? 1.0 : 0.0;
    sweeps += ev.backwardSweeps + ev.forwardSweeps;
    evaluations += 1.0;
    benchmark::DoNotOptimize(grad.data());
  }
  state.counters["warm_share"] = warmCount / evaluations;
  state.counters["sweeps_per_eval"] = sweeps / evaluations;
  state.counters["converged"] = ev.status == learn::SolveStatus::Converged;
}
BENCHMARK(BM_LatticeLikelihoodAndGradientWarm)->Unit(benchmark::kMillisecond)->MinTime(4.0);

// The same with the opt-in over-relaxation (SolverOptions::relaxation): state.range(0) / 100 is
// omega, 0 = adaptive. Pass counts are deterministic; compare them with the plain run above.
void BM_LikelihoodAndGradientRelaxed(benchmark::State& state) {
  const auto& f = fixture();
  learn::IocWorkspace ws;
  std::vector<double> grad(f.theta.size());
  learn::DemoEvaluation ev;
  learn::SolverOptions o;
  o.relaxation = static_cast<double>(state.range(0)) / 100.0;
  for (auto _ : state) {
    std::fill(grad.begin(), grad.end(), 0.0);
    ev = learn::evaluateDemonstration(f.theta, f.demos[0], ws, o, &grad);
    benchmark::DoNotOptimize(grad.data());
  }
  state.counters["backward_sweeps"] = ev.backwardSweeps;
  state.counters["forward_sweeps"] = ev.forwardSweeps;
  state.counters["converged"] = ev.status == learn::SolveStatus::Converged;
}
BENCHMARK(BM_LikelihoodAndGradientRelaxed)->Unit(benchmark::kMillisecond)->MinTime(1.0)->Arg(0)->Arg(130)->Arg(150);

void BM_SoftValuesOnly(benchmark::State& state) {
  const auto& f = fixture();
  learn::IocWorkspace ws;
  learn::DemoEvaluation ev;
  for (auto _ : state) {
    ev = learn::evaluateDemonstration(f.theta, f.demos[0], ws, {}, nullptr);
    benchmark::DoNotOptimize(ev.logLikelihood);
  }
  state.counters["backward_sweeps"] = ev.backwardSweeps;
}
BENCHMARK(BM_SoftValuesOnly)->Unit(benchmark::kMillisecond)->MinTime(2.0);

// The plain reference: synchronous (Jacobi) sweeps of the same soft Bellman update, scalar
// std::exp / std::log per neighbour, to the same tolerance, from the same +inf start.
void BM_ReferenceJacobiSoftValues(benchmark::State& state) {
  const auto& f = fixture();
  const auto& d = f.demos[0];
  const auto& g = f.stack->geometry();
  const auto costs = learn::cellCosts(f.theta, *f.stack).value();
  const int w = g.width, h = g.height;
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> v(g.cellCount()), next(g.cellCount());
  int sweeps = 0;
  for (auto _ : state) {
    std::fill(v.begin(), v.end(), inf);
    const std::size_t goal = g.index(d.goal().x, d.goal().y);
    v[goal] = 0.0;
    for (sweeps = 0; sweeps < 100000; ++sweeps) {
      double maxDelta = 0.0;
      for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
          const std::size_t i = g.index(x, y);
          if (i == goal || !d.passable[i]) {
            next[i] = v[i];
            continue;
          }
          double q[8];
          int n = 0;
          double m = inf;
          for (int dy = -1; dy <= 1; ++dy)
            for (int dx = -1; dx <= 1; ++dx) {
              if (dx == 0 && dy == 0) continue;
              const int nx = x + dx, ny = y + dy;
              if (!g.contains(nx, ny) || !d.passable(nx, ny)) continue;
              const std::size_t j = g.index(nx, ny);
              q[n] = ((dx != 0 && dy != 0) ? std::sqrt(2.0) : 1.0) * costs[j] + v[j];
              m = std::min(m, q[n]);
              ++n;
            }
          if (m == inf) {
            next[i] = inf;
            continue;
          }
          double s = 0.0;
          for (int k = 0; k < n; ++k) s += std::exp(m - q[k]);
          next[i] = m - std::log(s);
          maxDelta = std::max(maxDelta, v[i] == inf ? inf : std::abs(v[i] - next[i]));
        }
      v.swap(next);
      if (maxDelta <= 1e-9) break;
    }
    benchmark::DoNotOptimize(v.data());
  }
  state.counters["sweeps"] = sweeps;
}
BENCHMARK(BM_ReferenceJacobiSoftValues)->Unit(benchmark::kMillisecond)->Iterations(1);

// Training from the paper's random start, 2 threads, until converged (TrainOptions' tolerances),
// the iteration cap (100; LATNAV_BENCH_ITERS) or the paper's on-line budget of 30 s
// (LATNAV_BENCH_SECONDS); the result is the best so far when it stops. Wall time is what the
// target is about (real_time); the counters say how far it got.
void trainTwelve(benchmark::State& state, const std::vector<learn::Demonstration>& demos, bool whiten) {
  const auto& f = fixture();
  learn::TrainResult r;
  for (auto _ : state) {
    learn::TrainOptions o;
    o.threads = 2;
    o.whiten = whiten;
    if (std::getenv("LATNAV_BENCH_TOL")) o.solver.tolerance = std::atof(std::getenv("LATNAV_BENCH_TOL"));
    o.maxIterations = std::getenv("LATNAV_BENCH_ITERS") ? std::atoi(std::getenv("LATNAV_BENCH_ITERS")) : 100;
    if (std::getenv("LATNAV_BENCH_PROGRESS"))
      o.onIteration = [](int it, double ll, double g, double step) {
        std::fprintf(stderr, "iteration %d LL %.3f |g| %.3g step %.3g\n", it, ll, g, step);
      };
    const double seconds = std::getenv("LATNAV_BENCH_SECONDS") ? std::atof(std::getenv("LATNAV_BENCH_SECONDS")) : 30.0;
    r = learn::trainMaxEnt(demos, learn::randomWeights(f.stack->count(), 11), o, core::StopCondition::afterSeconds(seconds))
            .value();
  }
  {  // the likelihood of the weights the demonstrations came from, for scale
    std::vector<learn::IocWorkspace> ws;
    state.counters["ll_star_per_demo"] =
        learn::evaluateAll(f.theta, demos, ws, {}, nullptr, 2).logLikelihood / static_cast<double>(demos.size());
  }
  state.counters["iterations"] = static_cast<double>(r.history.size() - 1);
  state.counters["evaluations"] = r.evaluations;
  state.counters["ll_per_demo"] = r.logLikelihood / static_cast<double>(demos.size());
  state.counters["initial_ll_per_demo"] = r.initialLogLikelihood / static_cast<double>(demos.size());
  state.counters["seconds_to_99pct"] = [&] {  // first iteration within 1 % of the final LL gain
    const double target = r.initialLogLikelihood + 0.99 * (r.logLikelihood - r.initialLogLikelihood);
    for (const auto& h : r.history)
      if (h.logLikelihood >= target) return h.seconds;
    return r.history.back().seconds;
  }();
  state.SetLabel(learn::toString(r.status));
}

//! The target: 12 demonstrations sampled from the model (Arg 1: whitened search, the default;
//! Arg 0: plain L-BFGS on theta, the reference in the same run).
void BM_TrainTwelveDemonstrations(benchmark::State& state) { trainTwelve(state, fixture().sampled, state.range(0) != 0); }
BENCHMARK(BM_TrainTwelveDemonstrations)->Unit(benchmark::kMillisecond)->Iterations(1)->UseRealTime()->Arg(1)->Arg(0);

//! Minimum-cost paths (a driver without noise): the likelihood rises without bound as the cost
//! scale grows, so this runs to the iteration cap or the budget, never to convergence.
void BM_TrainTwelveMinimumCostPaths(benchmark::State& state) { trainTwelve(state, fixture().demos, true); }
BENCHMARK(BM_TrainTwelveMinimumCostPaths)->Unit(benchmark::kMillisecond)->Iterations(1)->UseRealTime();

}  // namespace
