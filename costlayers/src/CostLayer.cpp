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

void combineInto(core::CostGrid& master, const core::CostGrid& layer, CombineRule rule, const CellWindow& window) {
  const CellWindow w = window.clipped(master.geometry());
  const int width = master.width();
  constexpr float kInf = std::numeric_limits<float>::infinity();
  float* m = master.data();
  const float* l = layer.data();
  for (int y = w.y0; y < w.y1; ++y) {
    const std::size_t row = static_cast<std::size_t>(y) * static_cast<std::size_t>(width);
    for (int x = w.x0; x < w.x1; ++x) {
      const std::size_t i = row + static_cast<std::size_t>(x);
      const float v = l[i];
      if (v != v) continue;  // unknown in the layer: no information
      float& out = m[i];
      if (out != out) {      // unknown so far: take the layer's value
        out = v;
        continue;
      }
      if (out == kInf) continue;  // lethal wins
      switch (rule) {
        case CombineRule::Max: out = v > out ? v : out; break;
        case CombineRule::Sum: out = out + v; break;
        case CombineRule::Overwrite: out = v; break;
      }
    }
  }
}

}  // namespace latnav::costlayers
