#include "latnav/learn/HeadingFeatures.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace latnav::learn {
namespace {

//! "No target on this line": large against any squared distance on a grid (< 1e9 cells across), small
//! enough that differences of such values stay exact to well below a cell.
constexpr double kFar = 1e12;

//! Felzenszwalb-Huttenlocher: the squared distance transform of f along one line (in place):
//! f(q) <- min_p (q - p)^2 + f(p), by the lower envelope of the parabolas rooted at each p.
void squaredDistance1d(std::vector<double>& f, std::vector<double>& d, std::vector<int>& v, std::vector<double>& z) {
  const std::size_t n = f.size();
  d.resize(n);
  v.resize(n);
  z.resize(n + 1);
  std::size_t k = 0;
  v[0] = 0;
  z[0] = -std::numeric_limits<double>::infinity();
  z[1] = std::numeric_limits<double>::infinity();
  const auto root = [&](std::size_t q, std::size_t p) {
    const double dq = static_cast<double>(q), dp = static_cast<double>(p);
    return ((f[q] + dq * dq) - (f[p] + dp * dp)) / (2.0 * (dq - dp));
  };
  for (std::size_t q = 1; q < n; ++q) {
    double s = root(q, static_cast<std::size_t>(v[k]));
    while (s <= z[k]) {  // z[0] = -inf ends the loop at k = 0
      --k;
      s = root(q, static_cast<std::size_t>(v[k]));
    }
    ++k;
    v[k] = static_cast<int>(q);
    z[k] = s;
    z[k + 1] = std::numeric_limits<double>::infinity();
  }
  k = 0;
  for (std::size_t q = 0; q < n; ++q) {
    while (z[k + 1] < static_cast<double>(q)) ++k;
    const double dq = static_cast<double>(q) - v[k];
    d[q] = dq * dq + f[static_cast<std::size_t>(v[k])];
  }
  f.swap(d);
}

//! Exact Euclidean distance [cells] from every cell to the nearest cell where `target` is set.
std::vector<double> distanceTransform(const std::vector<std::uint8_t>& target, int w, int h) {
  std::vector<double> g(target.size());
  for (std::size_t i = 0; i < target.size(); ++i) g[i] = target[i] ? 0.0 : kFar;
  std::vector<double> line, d, z;
  std::vector<int> v;
  for (int x = 0; x < w; ++x) {
    line.resize(static_cast<std::size_t>(h));
    for (int y = 0; y < h; ++y) line[static_cast<std::size_t>(y)] = g[static_cast<std::size_t>(y) * w + x];
    squaredDistance1d(line, d, v, z);
    for (int y = 0; y < h; ++y) g[static_cast<std::size_t>(y) * w + x] = line[static_cast<std::size_t>(y)];
  }
  for (int y = 0; y < h; ++y) {
    line.assign(g.begin() + static_cast<std::ptrdiff_t>(y) * w, g.begin() + static_cast<std::ptrdiff_t>(y + 1) * w);
    squaredDistance1d(line, d, v, z);
    std::copy(line.begin(), line.end(), g.begin() + static_cast<std::ptrdiff_t>(y) * w);
  }
  for (double& x : g) x = x >= kFar / 2 ? std::numeric_limits<double>::infinity() : std::sqrt(x);
  return g;
}

}  // namespace

core::Expected<HeadingFeatureSpec> HeadingFeatureSpec::parse(const std::string& name) {
  const auto colon = name.find(':');
  if (colon == std::string::npos || colon == 0 || colon + 1 == name.size())
    return core::makeError("heading feature '" + name + "': expected KIND:SOURCE, e.g. wrong_side:road");
  HeadingFeatureSpec s{name.substr(0, colon), name.substr(colon + 1)};
  if (s.kind != "wrong_side")
    return core::makeError("heading feature '" + name + "': unknown kind '" + s.kind + "' (expected wrong_side)");
  return s;
}

core::Expected<HeadingFeatures> computeHeadingFeatures(const perception::FeatureStack& stack,
                                                       const std::vector<HeadingFeatureSpec>& specs,
                                                       const primitives::HeadingSet& headings) {
  const auto& geo = stack.geometry();
  const int w = geo.width, h = geo.height, nb = headings.count();
  HeadingFeatures out;
  out.specs = specs;
  out.headingCount = nb;
  out.cells = geo.cellCount();
  out.values.assign(specs.size() * static_cast<std::size_t>(nb) * out.cells, 0.0f);
  for (std::size_t f = 0; f < specs.size(); ++f) {
    const auto& spec = specs[f];
    if (spec.kind != "wrong_side")
      return core::makeError("heading feature '" + spec.name() + "': unknown kind '" + spec.kind + "' (expected wrong_side)");
    const auto src = stack.indexOf(spec.source);
    if (!src) {
      std::string have;
      for (const auto& n : stack.names()) have += (have.empty() ? "" : ", ") + n;
      return core::makeError("heading feature '" + spec.name() + "': the feature stack has no feature '" + spec.source +
                             "' (it has: " + have + ")");
    }
    std::vector<std::uint8_t> on(out.cells), off(out.cells);
    for (std::size_t c = 0; c < out.cells; ++c) {
      on[c] = stack.features(c)[*src] > 0.5f;
      off[c] = !on[c];
    }
    const std::vector<double> d = distanceTransform(off, w, h);
    std::vector<double> ux(static_cast<std::size_t>(nb)), uy(static_cast<std::size_t>(nb));
    for (int b = 0; b < nb; ++b) {
      ux[static_cast<std::size_t>(b)] = std::cos(headings.angle(b));
      uy[static_cast<std::size_t>(b)] = std::sin(headings.angle(b));
    }
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const std::size_t c = geo.index(x, y);
        if (!on[c]) continue;
        // Central differences where both neighbours are inside (one-sided at the border).
        const double dl = x > 0 ? d[c - 1] : d[c], dr = x + 1 < w ? d[c + 1] : d[c];
        const double dd = y > 0 ? d[c - static_cast<std::size_t>(w)] : d[c];
        const double du = y + 1 < h ? d[c + static_cast<std::size_t>(w)] : d[c];
        const double gx = dr - dl, gy = du - dd;
        if (!std::isfinite(gx) || !std::isfinite(gy) || (gx == 0.0 && gy == 0.0)) continue;
        for (int b = 0; b < nb; ++b) {
          const double cross = ux[static_cast<std::size_t>(b)] * gy - uy[static_cast<std::size_t>(b)] * gx;
          if (cross < 0.0)
            out.values[(f * static_cast<std::size_t>(nb) + static_cast<std::size_t>(b)) * out.cells + c] = 1.0f;
        }
      }
  }
  return out;
}

}  // namespace latnav::learn
