#include "latnav/costlayers/CostLayer.hpp"

#include <cmath>
#include <limits>

namespace latnav::costlayers {

const char* toString(CombineRule r) {
  switch (r) {
    case CombineRule::Max: return "max";
    case CombineRule::Sum: return "sum";
    case CombineRule::Overwrite: return "overwrite";
  }
  return "unknown";
}

core::Expected<CombineRule> parseCombineRule(const std::string& text) {
  if (text == "max") return CombineRule::Max;
  if (text == "sum") return CombineRule::Sum;
  if (text == "overwrite") return CombineRule::Overwrite;
  return core::makeError("combine: expected one of max, sum, overwrite, got '" + text + "'");
}

namespace {
template <CombineRule Rule>
void combineRows(core::CostGrid& master, const core::CostGrid& layer, const CellWindow& w) {
  constexpr float kInf = std::numeric_limits<float>::infinity();
  const std::size_t width = static_cast<std::size_t>(master.width());
  for (int y = w.y0; y < w.y1; ++y) {
    float* m = master.data() + static_cast<std::size_t>(y) * width;
    const float* l = layer.data() + static_cast<std::size_t>(y) * width;
    // Branch-free selects, so the compiler vectorises the row (NaN and lethal cells are
    // scattered, and branches on them mispredict). The file is built with -fno-trapping-math:
    // otherwise GCC will not compute the sum for cells whose result is then discarded.
    for (int x = w.x0; x < w.x1; ++x) {
      const float v = l[x];
      const float old = m[x];
      float combined;
      if constexpr (Rule == CombineRule::Max) {
        combined = v > old ? v : old;
      } else if constexpr (Rule == CombineRule::Sum) {
        combined = old + v;
      } else {
        combined = v;
      }
      combined = old != old ? v : combined;                  // unknown so far: take the layer's value
      const bool keep = (v != v) | (old == kInf);          // no information in the layer / lethal wins
      m[x] = keep ? old : combined;
    }
  }
}
}  // namespace

void combineInto(core::CostGrid& master, const core::CostGrid& layer, CombineRule rule, const CellWindow& window) {
  const CellWindow w = window.clipped(master.geometry());
  switch (rule) {
    case CombineRule::Max: combineRows<CombineRule::Max>(master, layer, w); break;
    case CombineRule::Sum: combineRows<CombineRule::Sum>(master, layer, w); break;
    case CombineRule::Overwrite: combineRows<CombineRule::Overwrite>(master, layer, w); break;
  }
}

}  // namespace latnav::costlayers
