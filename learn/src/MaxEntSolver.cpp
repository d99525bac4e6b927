// MaxEnt IOC, the solver: soft value iteration towards a goal (hard sweeps, log-space and linear
// Gauss-Seidel passes), the forward visitation pass, the per-demonstration log-likelihood and
// gradient, path sampling and the most likely path. Training: MaxEntTraining.cpp; the optimiser:
// TrainLoop.cpp.
#include "latnav/learn/MaxEntIoc.hpp"

#include "VectorExp.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstring>
#include <limits>
#include <mutex>
#include <queue>
#include <sstream>

namespace latnav::learn {

using core::CellIndex;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kSqrt2 = 1.41421356237309504880;
//! theta^T phi is clamped here: exp(20) = 4.9e8 nats per cell is impassable in all but name, and
//! the clamp keeps every sum finite whatever the weights (the gradient is 0 where it clamps). It
//! also keeps the values' rounding small: behind such cells values are ~1e9-1e11, rounded to
//! ~1e-5 nats, while with exp(60) they were rounded to more than c_min and the differences
//! B(s) - B(n) in the coefficients were noise (exp(+noise): y overflowed in every fallback round,
//! and training from random weights spent 19 s in one evaluation that then failed).
// kMaxExponent (MaxEntIoc.hpp) is 20.

struct Neighbourhood {
  std::ptrdiff_t offset[8];
  double length[8];
  int dx[8], dy[8];
  explicit Neighbourhood(int paddedWidth) {
    int k = 0;
    for (int dy_ = -1; dy_ <= 1; ++dy_)
      for (int dx_ = -1; dx_ <= 1; ++dx_) {
        if (dx_ == 0 && dy_ == 0) continue;
        dx[k] = dx_;
        dy[k] = dy_;
        offset[k] = static_cast<std::ptrdiff_t>(dy_) * paddedWidth + dx_;
        length[k] = (dx_ != 0 && dy_ != 0) ? kSqrt2 : 1.0;
        ++k;
      }
  }
};

inline bool pastDeadline(const SolverOptions& o) {
  return o.deadline != core::StopCondition::Clock::time_point::max() && core::StopCondition::Clock::now() >= o.deadline;
}

//! The soft Bellman update of one cell from its neighbours' current values; +inf when no
//! neighbour has a finite value.
inline double softUpdate(const double* value, const double* cost, std::size_t i, const Neighbourhood& nb) {
  double q[8];
  double m = kInf;
  for (int k = 0; k < 8; ++k) {
    const std::size_t j = i + static_cast<std::size_t>(nb.offset[k]);
    q[k] = nb.length[k] * cost[j] + value[j];
    m = std::min(m, q[k]);
  }
  if (m == kInf) return kInf;
  double s = 0.0;
  for (int k = 0; k < 8; ++k) s += std::exp(m - q[k]);
  return m - std::log(s);
}

//! One Gauss-Seidel sweep in raster order with the given directions. Returns the largest change;
//! counts cells that went from +inf to finite.
double backwardSweep(IocWorkspace& ws, const Neighbourhood& nb, std::size_t goal, bool xForward, bool yForward,
                     std::size_t& newlyFinite) {
  const int w = ws.width, h = ws.height;
  double* value = ws.value.data();
  const double* cost = ws.cost.data();
  double maxDelta = 0.0;
  for (int yi = 0; yi < h; ++yi) {
    const int y = yForward ? yi : h - 1 - yi;
    for (int xi = 0; xi < w; ++xi) {
      const int x = xForward ? xi : w - 1 - xi;
      const std::size_t i = ws.padded(x, y);
      if (cost[i] == kInf || i == goal) continue;
      const double v = softUpdate(value, cost, i, nb);
      if (v == kInf) continue;
      const double old = value[i];
      if (old == kInf) {
        ++newlyFinite;
        maxDelta = kInf;
      } else {
        maxDelta = std::max(maxDelta, std::abs(old - v));
      }
      value[i] = v;
    }
  }
  return maxDelta;
}

constexpr bool kOrderX[4] = {true, false, true, false};
constexpr bool kOrderY[4] = {true, true, false, false};

//! ws.order = the cells with a finite value, by increasing value: an LSD radix sort on the value
//! quantised to kKeyStep nats (64-bit keys; only the passes that the largest key needs, two for
//! values up to ~5e5 nats). Ties are broken by raster order. An absolute resolution (not a float's
//! relative one) keeps the order meaningful where values are large, e.g. behind near-impassable
//! cells; neighbours on a path differ by at least c_min, far more than the step.
constexpr double kKeyStep = 0.25;
void sortByKey(IocWorkspace& ws, const std::vector<double>& key, double limit = kInf,
               const std::vector<double>* filter = nullptr) {
  ws.order.clear();
  ws.keys.clear();
  const int w = ws.width, h = ws.height;
  constexpr double kKeyScale = 1.0 / kKeyStep;
  constexpr double kKeyMax = 9.0e18;  // < 2^63
  std::uint64_t top = 0;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const std::size_t i = ws.padded(x, y);
      if (key[i] == kInf || ws.cost[i] == kInf || (filter != nullptr ? (*filter)[i] : key[i]) > limit) continue;
      const auto k = static_cast<std::uint64_t>(std::clamp(key[i] * kKeyScale, 0.0, kKeyMax));
      top = std::max(top, k);
      ws.keys.push_back(k);
      ws.order.push_back(static_cast<std::uint32_t>(i));
    }
  const std::size_t n = ws.order.size();
  ws.orderScratch.resize(n);
  ws.keyScratch.resize(n);
  constexpr int kBits = 11;
  constexpr std::uint64_t kBuckets = std::uint64_t{1} << kBits;
  std::uint32_t count[kBuckets];
  for (int shift = 0; shift < 64 && (top >> shift) != 0; shift += kBits) {
    std::fill(count, count + kBuckets, 0u);
    for (std::size_t k = 0; k < n; ++k) ++count[(ws.keys[k] >> shift) & (kBuckets - 1)];
    std::uint32_t sum = 0;
    for (auto& c : count) {
      const std::uint32_t t = c;
      c = sum;
      sum += t;
    }
    for (std::size_t k = 0; k < n; ++k) {
      const auto b = static_cast<std::size_t>((ws.keys[k] >> shift) & (kBuckets - 1));
      ws.keyScratch[count[b]] = ws.keys[k];
      ws.orderScratch[count[b]++] = ws.order[k];
    }
    ws.keys.swap(ws.keyScratch);
    ws.order.swap(ws.orderScratch);
  }
}

//! Log-space Gauss-Seidel passes over ws.order on ws.value until a pass changes W by less than
//! `untilDelta`. Returns the passes, -1 at the limit, -2 past the deadline.
int logSpacePasses(IocWorkspace& ws, const Neighbourhood& nb, std::size_t goal, const SolverOptions& o,
                   double untilDelta) {
  double* value = ws.value.data();
  const double* cost = ws.cost.data();
  for (int pass = 0; pass < o.maxSweeps; ++pass) {
    double maxDelta = 0.0;
    for (const std::uint32_t i : ws.order) {
      if (i == goal) continue;
      const double v = softUpdate(value, cost, i, nb);
      maxDelta = std::max(maxDelta, std::abs(value[i] - v));
      value[i] = v;
    }
    if (maxDelta <= untilDelta) return pass + 1;
    if (pastDeadline(o)) return -2;
  }
  return -1;
}

//! Soft values: raster sweeps in the four diagonal orders from +inf until every reachable cell
//! has a (finite, upper-bound) value, then Gauss-Seidel passes over the cells in order of
//! increasing value until the largest change is below the tolerance. Returns the sweeps and
//! passes used, -1 at the limit, -2 past the deadline.
int runBackward(IocWorkspace& ws, const Neighbourhood& nb, std::size_t goal, const SolverOptions& o) {
  std::fill(ws.value.begin(), ws.value.end(), kInf);
  ws.value[goal] = 0.0;
  int sweep = 0;
  for (;; ++sweep) {
    if (sweep >= o.maxSweeps) return -1;
    std::size_t newlyFinite = 0;
    const double d = backwardSweep(ws, nb, goal, kOrderX[sweep % 4], kOrderY[sweep % 4], newlyFinite);
    if (sweep >= 3 && newlyFinite == 0) {
      if (d <= o.tolerance) return sweep + 1;
      break;
    }
    if (pastDeadline(o)) return -2;
  }
  ++sweep;
  sortByKey(ws, ws.value);
  const int passes = logSpacePasses(ws, nb, goal, o, o.tolerance);
  return passes < 0 ? passes : sweep + passes;
}

//! Hard (min-plus) costs by raster sweeps in the four diagonal orders until nothing changes.
//! kToGoal: the cost-to-go B towards `source` (entering a neighbour n costs l c(n)), an upper
//! bound of the soft value W and a good order for the soft passes; otherwise the cost F from
//! `source` (entering s costs l c(s)). Cheap: no transcendental functions. Returns the sweeps
//! used, -1 at the limit, -2 past the deadline.
template <bool kToGoal>
int hardSweepsInto(IocWorkspace& ws, const Neighbourhood& nb, std::size_t source, const SolverOptions& o,
                   std::vector<double>& out) {
  std::fill(out.begin(), out.end(), kInf);
  out[source] = 0.0;
  const int w = ws.width, h = ws.height;
  double* hard = out.data();
  const double* cost = ws.cost.data();
  for (int sweep = 0; sweep < o.maxSweeps; ++sweep) {
    bool changed = false;
    const bool xf = kOrderX[sweep % 4], yf = kOrderY[sweep % 4];
    for (int yi = 0; yi < h; ++yi) {
      const int y = yf ? yi : h - 1 - yi;
      for (int xi = 0; xi < w; ++xi) {
        const int x = xf ? xi : w - 1 - xi;
        const std::size_t i = ws.padded(x, y);
        if (cost[i] == kInf || i == source) continue;
        double m = hard[i];
        for (int k = 0; k < 8; ++k) {
          const std::size_t j = i + static_cast<std::size_t>(nb.offset[k]);
          if constexpr (kToGoal)
            m = std::min(m, nb.length[k] * cost[j] + hard[j]);
          else
            m = std::min(m, hard[j] + nb.length[k] * cost[i]);
        }
        if (m < hard[i]) {
          hard[i] = m;
          changed = true;
        }
      }
    }
    if (!changed && sweep >= 3) return sweep + 1;
    if (pastDeadline(o)) return -2;
  }
  return -1;
}
int hardSweeps(IocWorkspace& ws, const Neighbourhood& nb, std::size_t goal, const SolverOptions& o) {
  return hardSweepsInto<true>(ws, nb, goal, o, ws.hard);
}

//! The linear system in rank space (cells numbered by their place in ws.order, so that every pass
//! streams through memory): coef[r][k] = exp(B(s) - B(n) - l_k c(n)) for the step from s = cell of
//! rank r to its neighbour k (0 where n cannot be entered; none out of the goal), and the
//! neighbours' ranks (nOrder where n is not in the order: a slot that stays 0). With y = exp(B - W)
//! the soft Bellman equation becomes the linear y(s) = sum_k coef[s][k] y(n_k), y(goal) = 1, and
//! the policy is P(s -> n) = coef y(n) / y(s). coefIn[r][k] is the coefficient of the step from
//! neighbour k into s (the transposed system of the forward pass), also streamed.
void computeCoefficients(IocWorkspace& ws, const Neighbourhood& nb, std::size_t goal, const std::vector<double>& b) {
  const std::size_t n = ws.order.size();
  const auto sentinel = static_cast<std::uint32_t>(n);
  std::fill(ws.rank.begin(), ws.rank.end(), sentinel);
  for (std::size_t r = 0; r < n; ++r) ws.rank[ws.order[r]] = static_cast<std::uint32_t>(r);
  ws.neighbourRank.resize(n * 8);
  ws.coef.resize(n * 8);
  ws.coefIn.resize(n * 8);
  // The exponents first, then one vectorised exp over all of them, then the exact zeros.
  for (std::size_t r = 0; r < n; ++r) {
    const std::size_t i = ws.order[r];
    double* c = ws.coef.data() + r * 8;
    std::uint32_t* nr = ws.neighbourRank.data() + r * 8;
    for (int k = 0; k < 8; ++k) {
      const std::size_t j = i + static_cast<std::size_t>(nb.offset[k]);
      nr[k] = ws.rank[j];
      c[k] = nr[k] == sentinel ? 0.0 : b[i] - b[j] - nb.length[k] * ws.cost[j];
    }
  }
  detail::expArray(ws.coef.data(), ws.coef.data(), n * 8);
  for (std::size_t r = 0; r < n; ++r) {
    double* c = ws.coef.data() + r * 8;
    const std::uint32_t* nr = ws.neighbourRank.data() + r * 8;
    const bool isGoal = ws.order[r] == goal;  // absorbing: no step out of the goal
    for (int k = 0; k < 8; ++k)
      if (isGoal || nr[k] == sentinel) c[k] = 0.0;
  }
  for (std::size_t r = 0; r < n; ++r) {
    const std::uint32_t* nr = ws.neighbourRank.data() + r * 8;
    double* in = ws.coefIn.data() + r * 8;
    for (int k = 0; k < 8; ++k)
      in[k] = nr[k] == sentinel ? 0.0 : ws.coef[static_cast<std::size_t>(nr[k]) * 8 + static_cast<std::size_t>(7 - k)];
  }
  ws.scaled.assign(n + 1, 1.0);  // within capacity: no allocation once warm
  ws.scaled[n] = 0.0;
}

//! Over-relaxation of the linear passes (SolverOptions::relaxation; off by default: it does not
//! pay on this system). From y = 1 the passes first go through a long transient (the soft
//! corrections grow along every path by nearly the same factor per pass while paths with more
//! uphill steps keep adding weight); near the fixed point the residual decays by q ~ 0.3-0.45 per
//! pass. SOR compounds its overshoot along every chain of downhill reads (hundreds of cells): on
//! the 400 x 400 benchmark omega = 1.3 / 1.5 / 1.7 from the 5th pass raised the residual 50-100
//! fold and the passes from 32 to 45 / 61 / 76; even in the tail (residual < 1e-2, 1e-4 or 1e-5,
//! omega 1.08-1.2) the residual grew 10-35 fold in one pass and the safeguard's fallback cost 2-8
//! passes. What this implements: Gauss-Seidel until the residual is below kRelaxBelow and decays
//! at a settled ratio q, then omega = 2 / (1 + sqrt(1 - q)) or the configured omega; the residual
//! is always the plain Gauss-Seidel change at the current iterate (the plain stopping rule), y and
//! G stay positive (a relaxed value <= 0 is replaced by the plain one), and a residual that grows
//! while relaxed switches back to omega = 1 for the rest of the solve, so the answer is the plain
//! solver's to the tolerance.
constexpr double kRelaxBelow = 1e-2;
class Relaxation {
 public:
  explicit Relaxation(double setting) : setting_(setting) {}
  double omega() const { return omega_; }
  void afterPass(double residual) {
    if (setting_ == 1.0 || off_) return;
    if (omega_ > 1.0) {
      if (residual > prev_) {
        omega_ = 1.0;
        off_ = true;
      }
    } else if (prev_ > 0.0 && residual > 0.0) {
      const double ratio = residual / prev_;
      if (residual < kRelaxBelow && ratio < 1.0 && std::abs(ratio - prevRatio_) < 0.1 * ratio)
        omega_ = setting_ > 1.0 && setting_ < 2.0 ? setting_ : std::min(1.8, 2.0 / (1.0 + std::sqrt(1.0 - ratio)));
      prevRatio_ = ratio;
    }
    prev_ = residual;
  }

 private:
  double setting_;
  double omega_ = 1.0;
  double prev_ = 0.0, prevRatio_ = -1.0;
  bool off_ = false;
};

//! Gauss-Seidel passes of the linear equation for y in order of increasing B, from y = 1 (a lower
//! bound; without over-relaxation the iterates grow monotonically to the solution and are the
//! log-space Gauss-Seidel iterates, without an exp or a log per neighbour). Returns passes, -1 at
//! the limit, -2 past the deadline, -3 when y would overflow (soft corrections beyond ~690 nats:
//! log space instead) or underflow.
int linearBackward(IocWorkspace& ws, std::size_t goal, const SolverOptions& o) {
  const std::size_t n = ws.order.size();
  double* y = ws.scaled.data();
  const double* coef = ws.coef.data();
  const std::uint32_t* nr = ws.neighbourRank.data();
  const std::size_t goalRank = ws.rank[goal];
  double top = 0.0, bottom = kInf;
  Relaxation relax(o.relaxation);
  for (int pass = 0; pass < o.maxSweeps; ++pass) {
    double maxRel = 0.0;
    const double omega = relax.omega();
    for (std::size_t r = 0; r < n; ++r) {
      if (r == goalRank) continue;
      const double* c = coef + r * 8;
      const std::uint32_t* q = nr + r * 8;
      double v = 0.0;
      for (int k = 0; k < 8; ++k) v += c[k] * y[q[k]];
      maxRel = std::max(maxRel, std::abs(v - y[r]) / v);  // = 1 - exp(-dW): about the change of W
      const double relaxed = y[r] + omega * (v - y[r]);
      if (relaxed > 0.0) v = relaxed;  // y > 0 (W finite) whatever omega does
      y[r] = v;
      top = std::max(top, v);
      bottom = std::min(bottom, v);
    }
    relax.afterPass(maxRel);
    // Cold, y >= 1 (about, when relaxed); from a warm start y < 1 where W rose above the
    // reference, and it must not underflow either.
    if (!(top < o.scaledLimit) || !(bottom * o.scaledLimit > 1.0)) return -3;
    if (maxRel <= o.tolerance) {
      for (std::size_t r = 0; r < n; ++r) {
        if (!(y[r] < o.scaledLimit)) return -3;
        ws.value[ws.order[r]] = ws.hard[ws.order[r]] - std::log(y[r]);
      }
      return pass + 1;
    }
    if (pastDeadline(o)) return -2;
  }
  return -1;
}

//! Expected visits D = G y from G(s) = [s = start] / y(s) + sum_k G(n_k) coefIn[s][k] (the
//! transposed system), by passes in order of decreasing B: mass flows mostly downhill. The same
//! optional over-relaxation.
int linearForward(IocWorkspace& ws, const Neighbourhood& nb, std::size_t start, const SolverOptions& o) {
  const std::size_t n = ws.order.size();
  ws.flow.assign(n + 1, 0.0);  // G by rank; within capacity
  double* g = ws.flow.data();
  const double* in = ws.coefIn.data();
  const std::uint32_t* nr = ws.neighbourRank.data();
  const double* y = ws.scaled.data();
  const std::size_t startRank = ws.rank[start];
  Relaxation relax(o.relaxation);
  for (int pass = 0; pass < o.maxSweeps; ++pass) {
    double maxRel = 0.0;
    const double omega = relax.omega();
    for (std::size_t r = n; r-- > 0;) {
      const double* c = in + r * 8;
      const std::uint32_t* q = nr + r * 8;
      double v = r == startRank ? 1.0 / y[r] : 0.0;
      for (int k = 0; k < 8; ++k) v += g[q[k]] * c[k];
      maxRel = std::max(maxRel, std::abs(v - g[r]) * y[r]);  // the change of D = G y
      const double relaxed = g[r] + omega * (v - g[r]);
      g[r] = relaxed >= 0.0 ? relaxed : v;  // G >= 0 whatever omega does
    }
    if (pass >= 1) relax.afterPass(maxRel);
    if (pass >= 1 && maxRel <= o.tolerance) {
      std::fill(ws.visits.begin(), ws.visits.end(), 0.0);
      std::fill(ws.entries.begin(), ws.entries.end(), 0.0);
      for (std::size_t r = 0; r < n; ++r) {
        const double* c = in + r * 8;
        const std::uint32_t* q = nr + r * 8;
        double e = 0.0;
        for (int k = 0; k < 8; ++k) e += g[q[k]] * c[k] * nb.length[k];
        ws.entries[ws.order[r]] = e * y[r];  // expected l-weighted entries
        ws.visits[ws.order[r]] = g[r] * y[r];
      }
      return pass + 1;
    }
    if (pastDeadline(o)) return -2;
  }
  return -1;
}

//! The soft values W (ws.value), the order, y and the coefficients for the forward pass.
//! Returns sweeps + passes, -1 at the limit, -2 past the deadline.
//! With `warm` (the soft values of an earlier solve on the same cells and goal), those values are
//! the reference potential and the order instead of B: y starts at 1, i.e. at the earlier W, and
//! there are no hard sweeps. The passes converge from any start (a contraction); not monotonically.
//! `relevant` (optional): the start, then the other cells whose values matter (the
//! demonstration's). Then only the cells s whose hard cost through them, F(s) + B(s) (F: the hard
//! cost from the start), is at most kRelevantMargin nats above the largest of the relevant cells'
//! are solved for; the others are left out like impassable cells (W there is the reference).
//! Every path from the start through a left-out cell costs at least F(s) + B(s), i.e. more than
//! the margin above the start's cheapest path, so those paths weigh about exp(-margin) relative
//! to Z(start): the LL changes by ~1e-13 at most, and LL and gradient are exact for the model
//! without those cells (consistent for the search). The region is an ellipse-like band around
//! the cheap routes from the start to the goal (and around the demonstration), a fraction of the
//! cells within the margin of the goal's cost-to-go alone.
constexpr double kRelevantMargin = 30.0;
double relevantLimit(const std::vector<double>& key, const std::vector<std::size_t>* relevant) {
  if (relevant == nullptr || relevant->empty()) return kInf;
  double top = 0.0;
  for (const std::size_t i : *relevant)
    if (key[i] < kInf) top = std::max(top, key[i]);  // lethal cells on the path: never entered
  return top + kRelevantMargin;
}

int solveBackward(IocWorkspace& ws, const Neighbourhood& nb, std::size_t goal, const SolverOptions& o,
                  const std::vector<double>* warm = nullptr, const std::vector<std::size_t>* relevant = nullptr) {
  int hs = 0;
  const bool warmStart = warm != nullptr && warm->size() == ws.hard.size() && !o.logSpace;
  if (warmStart) {
    ws.hard = *warm;  // same size: no allocation
  } else {
    hs = hardSweeps(ws, nb, goal, o);
    if (hs < 0) return hs;
  }
  // The cells solved for: F + B within the margin (through[] holds F + B), the same set for every
  // re-sort below.
  const std::vector<double>* filter = nullptr;
  double limit = kInf;
  if (relevant != nullptr && !relevant->empty() && !o.logSpace) {
    const int fs = hardSweepsInto<false>(ws, nb, relevant->front(), o, ws.through);
    if (fs < 0) return fs;
    hs += fs;
    for (std::size_t i = 0; i < ws.through.size(); ++i) ws.through[i] += ws.hard[i];  // inf + finite = inf
    limit = relevantLimit(ws.through, relevant);
    filter = &ws.through;
  }
  sortByKey(ws, ws.hard, limit, filter);
  computeCoefficients(ws, nb, goal, ws.hard);
  if (o.logSpace) {  // the plain log-space solver, e.g. to compare
    const int logPasses = runBackward(ws, nb, goal, o);
    if (logPasses < 0) return logPasses;
    ws.hard = ws.value;  // same size: no allocation
    sortByKey(ws, ws.hard);
    computeCoefficients(ws, nb, goal, ws.hard);  // y = 1: B = W
    return hs + logPasses;
  }
  int used = hs;
  if (warmStart) {
    ws.value = ws.hard;  // the left-out cells keep their reference values
    const int lin = linearBackward(ws, goal, o);
    if (lin != -3) return lin;
    // W moved too far from the reference for y (over- or underflow): cold, from the hard sweeps.
    return solveBackward(ws, nb, goal, o, nullptr, relevant);
  }
  ws.value = ws.hard;  // W <= B: the log-space passes below start from an upper bound
  for (double threshold = 16.0;; threshold /= 16.0) {
    const int lin = linearBackward(ws, goal, o);
    if (lin >= 0) return used + lin;
    if (lin != -3) return lin;
    // Soft corrections B - W too large for exp: a few log-space passes (monotone from above)
    // bring W within `threshold` nats of its fixed point per pass, then B := W and again.
    const int lp = logSpacePasses(ws, nb, goal, o, threshold);
    if (lp < 0) return lp;
    used += lp;
    ws.hard = ws.value;
    sortByKey(ws, ws.hard, limit, filter);
    computeCoefficients(ws, nb, goal, ws.hard);
    if (threshold < o.tolerance) return -1;
  }
}

}  // namespace

const char* toString(SolveStatus s) {
  switch (s) {
    case SolveStatus::Converged: return "converged";
    case SolveStatus::NotConverged: return "not_converged";
    case SolveStatus::Unreachable: return "unreachable";
    case SolveStatus::Aborted: return "aborted";
  }
  return "?";
}

void IocWorkspace::resize(int w, int h) {
  if (w == width && h == height && !value.empty()) return;
  width = w;
  height = h;
  const std::size_t n = static_cast<std::size_t>(w + 2) * static_cast<std::size_t>(h + 2);
  expU.assign(n, 0.0);
  cost.assign(n, kInf);
  value.assign(n, kInf);
  visits.assign(n, 0.0);
  entries.assign(n, 0.0);
  hard.assign(n, kInf);
  through.assign(n, kInf);
  rank.assign(n, 0);
  for (auto* v : {&coef, &coefIn}) {
    v->clear();
    v->reserve(n * 8);
  }
  neighbourRank.clear();
  neighbourRank.reserve(n * 8);
  for (auto* v : {&scaled, &flow}) {
    v->clear();
    v->reserve(n + 1);
  }
  for (auto* v : {&order, &orderScratch}) {
    v->clear();
    v->reserve(n);
  }
  for (auto* v : {&keys, &keyScratch}) {
    v->clear();
    v->reserve(n);
  }
}

core::Expected<core::Grid<float>> cellCosts(const std::vector<double>& theta, const perception::FeatureStack& stack) {
  if (theta.size() != stack.count()) {
    std::ostringstream s;
    s << "weights: expected " << stack.count() << " (one per feature), got " << theta.size();
    return core::makeError(s.str());
  }
  for (std::size_t f = 0; f < theta.size(); ++f)
    if (!std::isfinite(theta[f]))
      return core::makeError("weights: weight " + std::to_string(f) + " (" + stack.info()[f].name + ") is not finite");
  core::Grid<float> out(stack.geometry());
  const std::size_t n = stack.count();
  for (std::size_t c = 0; c < stack.cellCount(); ++c) {
    out[c] = static_cast<float>(modelCellCost(rewardExponent(theta.data(), stack.features(c), n)));
  }
  return out;
}

int solveSoftValues(const std::vector<double>& cellCost, const core::Grid<std::uint8_t>& passable, CellIndex goal,
                    IocWorkspace& ws, const SolverOptions& options) {
  const auto& g = passable.geometry();
  ws.resize(g.width, g.height);
  std::fill(ws.cost.begin(), ws.cost.end(), kInf);
  for (int y = 0; y < g.height; ++y)
    for (int x = 0; x < g.width; ++x)
      if (passable(x, y) != 0) ws.cost[ws.padded(x, y)] = cellCost[g.index(x, y)];
  const Neighbourhood nb(ws.paddedWidth());
  return solveBackward(ws, nb, ws.padded(goal.x, goal.y), options);
}

DemoEvaluation evaluateDemonstration(const std::vector<double>& theta, const Demonstration& demo, IocWorkspace& ws,
                                     const SolverOptions& options, std::vector<double>* gradient,
                                     std::vector<double>* warmValues) {
  DemoEvaluation ev;
  const auto& stack = *demo.stack;
  const auto& g = stack.geometry();
  const std::size_t nf = stack.count();
  ws.resize(g.width, g.height);
  // Costs: theta^T phi per cell (in ws.hard as scratch: the hard sweeps refill it), one
  // vectorised exp over all cells, then c = c_min + exp(u).
  std::fill(ws.cost.begin(), ws.cost.end(), kInf);
  std::fill(ws.hard.begin(), ws.hard.end(), 0.0);
  // theta^T phi of kLanes cells at a time: independent sums the compiler keeps in vector lanes
  // (one cell's sum alone is a chain of dependent additions).
  constexpr int kLanes = 8;
  for (int y = 0; y < g.height; ++y) {
    const float* row = stack.features(g.index(0, y));
    double* out = ws.hard.data() + ws.padded(0, y);
    int x = 0;
    for (; x + kLanes <= g.width; x += kLanes) {
      double u[kLanes] = {};
      const float* phi = row + static_cast<std::size_t>(x) * nf;
      for (std::size_t f = 0; f < nf; ++f)
        for (int j = 0; j < kLanes; ++j) u[j] += theta[f] * static_cast<double>(phi[static_cast<std::size_t>(j) * nf + f]);
      for (int j = 0; j < kLanes; ++j) out[x + j] = std::min(u[j], kMaxExponent);
    }
    for (; x < g.width; ++x) {
      const float* phi = row + static_cast<std::size_t>(x) * nf;
      double u = 0.0;
      for (std::size_t f = 0; f < nf; ++f) u += theta[f] * static_cast<double>(phi[f]);
      out[x] = std::min(u, kMaxExponent);
    }
  }
  detail::expArray(ws.hard.data(), ws.expU.data(), ws.hard.size());
  for (int y = 0; y < g.height; ++y) {
    for (int x = 0; x < g.width; ++x) {
      const std::size_t i = ws.padded(x, y);
      const double c = kMinStepCost + ws.expU[i];  // modelCellCost, with exp taken vectorised above
      if (ws.hard[i] >= kMaxExponent) ws.expU[i] = 0.0;  // clamped: no gradient
      if (demo.passable(x, y) != 0) ws.cost[i] = c;
    }
  }
  const Neighbourhood nb(ws.paddedWidth());
  const std::size_t goal = ws.padded(demo.goal().x, demo.goal().y);
  const std::size_t start = ws.padded(demo.start().x, demo.start().y);

  // Empirical path cost.
  double pathCost = 0.0;
  for (std::size_t k = 1; k < demo.cells.size(); ++k) {
    const auto& a = demo.cells[k - 1];
    const auto& b = demo.cells[k];
    const double l = (a.x != b.x && a.y != b.y) ? kSqrt2 : 1.0;
    pathCost += l * ws.cost[ws.padded(b.x, b.y)];
  }
  ev.pathCost = pathCost;

  ws.relevant.clear();
  ws.relevant.push_back(start);
  for (const auto& c : demo.cells) ws.relevant.push_back(ws.padded(c.x, c.y));
  ev.backwardSweeps = solveBackward(ws, nb, goal, options, warmValues, options.wholeMap ? nullptr : &ws.relevant);
  if (ev.backwardSweeps < 0) {
    ev.status = ev.backwardSweeps == -2 ? SolveStatus::Aborted : SolveStatus::NotConverged;
    ev.logLikelihood = std::numeric_limits<double>::quiet_NaN();
    if (warmValues != nullptr) warmValues->clear();  // next time from the hard sweeps
    return ev;
  }
  if (warmValues != nullptr) {  // only a converged solve that reaches the start is kept
    if (ws.value[start] == kInf)
      warmValues->clear();
    else
      *warmValues = ws.value;
  }
  ev.softValue = ws.value[start];
  if (ev.softValue == kInf) {
    ev.status = SolveStatus::Unreachable;
    ev.logLikelihood = -kInf;
    return ev;
  }
  ev.logLikelihood = ev.softValue - pathCost;
  if (gradient == nullptr) return ev;

  ev.forwardSweeps = linearForward(ws, nb, start, options);
  if (ev.forwardSweeps < 0) {
    ev.status = ev.forwardSweeps == -2 ? SolveStatus::Aborted : SolveStatus::NotConverged;
    return ev;
  }
  ev.absorbed = ws.visits[goal];
  // The gradient's expected part.
  // In raster order (the features are read in the order they are stored); cells outside the
  // order have no expected entries.
  auto& grad = *gradient;
  for (int y = 0; y < g.height; ++y) {
    const float* row = stack.features(g.index(0, y));
    const std::size_t base = ws.padded(0, y);
    for (int x = 0; x < g.width; ++x) {
      const double wgt = ws.entries[base + static_cast<std::size_t>(x)] * ws.expU[base + static_cast<std::size_t>(x)];
      if (wgt == 0.0) continue;
      const float* phi = row + static_cast<std::size_t>(x) * nf;
      for (std::size_t f = 0; f < nf; ++f) grad[f] += wgt * static_cast<double>(phi[f]);
    }
  }
  for (std::size_t k = 1; k < demo.cells.size(); ++k) {
    const auto& a = demo.cells[k - 1];
    const auto& b = demo.cells[k];
    const double l = (a.x != b.x && a.y != b.y) ? kSqrt2 : 1.0;
    const double wgt = l * ws.expU[ws.padded(b.x, b.y)];
    const float* phi = stack.features(g.index(b.x, b.y));
    for (std::size_t f = 0; f < nf; ++f) grad[f] -= wgt * static_cast<double>(phi[f]);
  }
  return ev;
}

std::vector<CellIndex> samplePath(const IocWorkspace& ws, CellIndex start, CellIndex goal, std::mt19937_64& rng,
                                  std::size_t maxSteps) {
  const Neighbourhood nb(ws.paddedWidth());
  std::vector<CellIndex> path{start};
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  CellIndex c = start;
  for (std::size_t step = 0; step < maxSteps && !(c == goal); ++step) {
    const std::size_t i = ws.padded(c.x, c.y);
    if (ws.value[i] == kInf) break;
    double p[8], total = 0.0;
    for (int k = 0; k < 8; ++k) {
      const std::size_t j = i + static_cast<std::size_t>(nb.offset[k]);
      p[k] = ws.cost[j] == kInf ? 0.0 : std::exp(ws.value[i] - nb.length[k] * ws.cost[j] - ws.value[j]);
      total += p[k];
    }
    if (!(total > 0.0)) break;
    double r = uni(rng) * total;
    int k = 0;
    for (; k < 7; ++k) {
      if (r < p[k]) break;
      r -= p[k];
    }
    while (p[k] == 0.0 && k > 0) --k;  // rounding at the end of the range
    c = {c.x + nb.dx[k], c.y + nb.dy[k]};
    path.push_back(c);
  }
  return path;
}

std::vector<CellIndex> mostLikelyPath(const core::Grid<float>& cellCost, const core::Grid<std::uint8_t>& passable,
                                      CellIndex start, CellIndex goal, double* cost) {
  const auto& g = cellCost.geometry();
  if (!g.contains(start) || !g.contains(goal)) return {};
  const std::size_t n = g.cellCount();
  std::vector<double> dist(n, kInf);
  std::vector<std::int32_t> parent(n, -1);
  using Item = std::pair<double, std::size_t>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> open;
  const std::size_t s = g.index(start.x, start.y), t = g.index(goal.x, goal.y);
  dist[s] = 0.0;
  open.push({0.0, s});
  while (!open.empty()) {
    const auto [d, i] = open.top();
    open.pop();
    if (d > dist[i]) continue;
    if (i == t) break;
    const int x = static_cast<int>(i % static_cast<std::size_t>(g.width));
    const int y = static_cast<int>(i / static_cast<std::size_t>(g.width));
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        if (dx == 0 && dy == 0) continue;
        const int nx = x + dx, ny = y + dy;
        if (!g.contains(nx, ny) || passable(nx, ny) == 0) continue;
        const std::size_t j = g.index(nx, ny);
        const double nd = d + ((dx != 0 && dy != 0) ? kSqrt2 : 1.0) * static_cast<double>(cellCost[j]);
        if (nd < dist[j]) {
          dist[j] = nd;
          parent[j] = static_cast<std::int32_t>(i);
          open.push({nd, j});
        }
      }
  }
  if (dist[t] == kInf) return {};
  if (cost != nullptr) *cost = dist[t];
  std::vector<CellIndex> path;
  for (std::int64_t i = static_cast<std::int64_t>(t); i >= 0; i = parent[static_cast<std::size_t>(i)])
    path.push_back({static_cast<int>(static_cast<std::size_t>(i) % static_cast<std::size_t>(g.width)),
                    static_cast<int>(static_cast<std::size_t>(i) / static_cast<std::size_t>(g.width))});
  std::reverse(path.begin(), path.end());
  return path;
}

core::Grid<float> visitationGrid(const IocWorkspace& ws, const core::GridGeometry& geometry) {
  core::Grid<float> out(geometry, 0.0f);
  if (geometry.width != ws.width || geometry.height != ws.height) return out;
  for (int y = 0; y < ws.height; ++y)
    for (int x = 0; x < ws.width; ++x) out(x, y) = static_cast<float>(ws.visits[ws.padded(x, y)]);
  return out;
}

}  // namespace latnav::learn
