#include "latnav/perception/FeatureStack.hpp"

#include <sys/mman.h>
#include <yaml-cpp/yaml.h>

#if defined(__x86_64__) && defined(__GNUC__)
#include <immintrin.h>
#endif

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <limits>
#include <map>
#include <new>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <set>
#include <thread>

#include "latnav/core/AtomicFile.hpp"
#include "latnav/core/YamlParams.hpp"
#include "latnav/io/LayerStack.hpp"
#include "latnav/perception/Annotations.hpp"

namespace latnav::perception {

namespace {

constexpr const char* kBiasName = "bias";
constexpr const char* kBlurInfix = "_blur";
//! Blocks at least this large get 2 MB alignment and a transparent-huge-page hint.
constexpr std::size_t kHugePageBytes = std::size_t{2} << 20;
//! Most threads buildFeatureStack starts (rows are cheap; more only add start-up cost).
constexpr int kMaxBuildThreads = 16;
constexpr const char* kBlurDescription =
    "gaussian: sigma = radius / 2 cells, truncated at ceil(3 sigma), normalised to sum 1, zero outside the map";

//! Shortest text that reads back as the same double ("3", "1.5", "0.25").
std::string shortest(double v) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof(buf), v);
  return std::string(buf, r.ptr);
}

bool isIdentifier(const std::string& s) {
  if (s.empty()) return false;
  for (const char c : s)
    if (!((c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' || c == '-'))
      return false;
  return true;
}

std::string blurName(const FeatureMapSpec& m, double radius) {
  return m.source + kBlurInfix + shortest(radius) + (m.radiiInMeters ? "m" : "");
}

bool radiiOk(const std::vector<double>& radii, double maxValue) {
  std::set<double> seen;
  for (const double r : radii)
    if (!std::isfinite(r) || !(r > 0.0) || r > maxValue || !seen.insert(r).second) return false;
  return true;
}

using core::noRepeatedKeys;

std::string setLabel(const FeatureSet& set) {
  return (set.file.empty() ? std::string("feature set") : set.file) + (set.name.empty() ? "" : " ('" + set.name + "')");
}

core::Expected<FeatureSet> parseRoot(const YAML::Node& root, const std::string& file) {
  if (!root.IsMap())
    return core::makeError(file + ": expected a feature set (a mapping with name, maps, bias), got '" +
                           core::ParamReader::text(root) + "'");
  if (auto s = noRepeatedKeys(root, file, ""); !s) return s.error();
  FeatureSet set;
  set.file = file;
  core::ParamReader top(root, file, "");
  top.require("name", set.name, "a feature set name, not empty", [](const std::string& s) { return !s.empty(); })
      .get("description", set.description, "free text")
      .get("bias", set.bias, "true or false")
      .allow("maps");
  if (auto s = top.finish(); !s) return s.error();

  const YAML::Node maps = root["maps"];
  if (!maps) return core::makeError(top.where(root) + "missing key 'maps' (expected a list of binary maps)");
  if (!maps.IsSequence() || maps.size() == 0)
    return core::makeError(top.where(maps, "maps") +
                           ": expected a non-empty list of {source, radii | radii_m, "
                           "include_map}, got '" +
                           core::ParamReader::text(maps) + "'");

  const std::string radiiExpected =
      "a list of distinct blur radii in cells, each > 0 and <= " + shortest(kMaxBlurRadiusCells);
  const std::string radiiMExpected = "a list of distinct blur radii in metres, each > 0";
  std::set<std::string> names;
  for (std::size_t i = 0; i < maps.size(); ++i) {
    const YAML::Node m = maps[i];
    const std::string path = "maps[" + std::to_string(i) + "]";
    if (!m.IsMap())
      return core::makeError(top.where(m, path) + ": expected {source, radii | radii_m, include_map}, got '" +
                             core::ParamReader::text(m) + "'");
    if (auto s = noRepeatedKeys(m, file, path); !s) return s.error();
    core::ParamReader r(m, file, path);
    FeatureMapSpec spec;
    std::vector<double> radiiM;
    r.require("source", spec.source, "a map name of letters, digits, '_' or '-', not 'bias'",
              [](const std::string& s) { return isIdentifier(s) && s != kBiasName; })
        .get("radii", spec.radii, radiiExpected.c_str(),
             [](const std::vector<double>& v) { return radiiOk(v, kMaxBlurRadiusCells); })
        .get("radii_m", radiiM, radiiMExpected.c_str(),
             [](const std::vector<double>& v) { return radiiOk(v, std::numeric_limits<double>::max()); })
        .get("include_map", spec.includeMap, "true or false");
    if (auto s = r.finish(); !s) return s.error();
    if (m["radii"] && m["radii_m"])
      return core::makeError(r.where(m["radii_m"], "radii_m") +
                             ": give the radii in cells (radii) or in metres (radii_m), not both");
    if (m["radii_m"]) {
      spec.radii = radiiM;
      spec.radiiInMeters = true;
    }
    if (!spec.includeMap && spec.radii.empty())
      return core::makeError(r.where(m, path) + ": map '" + spec.source +
                             "' gives no feature: include_map is false and there are no radii");
    std::vector<std::string> mine;
    if (spec.includeMap) mine.push_back(spec.source);
    for (const double rad : spec.radii) mine.push_back(blurName(spec, rad));
    for (const std::string& n : mine)
      if (!names.insert(n).second)
        return core::makeError(r.where(m["source"], "source") + ": feature '" + n +
                               "' appears twice (each map once, each radius once)");
    set.maps.push_back(std::move(spec));
  }
  return set;
}

// The two 1D passes carry the arithmetic; on x86-64 they also get an AVX2 version chosen at load
// time. Without FMA contraction (ISO C++ mode) both versions round identically. Not under
// ThreadSanitizer: the clones' resolver (an ifunc) runs while the library is relocated, before
// the TSan runtime is initialised, and its instrumented code crashes the program at load.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && !defined(__SANITIZE_THREAD__)
#define LATNAV_FEATURE_CLONES __attribute__((target_clones("avx2", "default")))
#else
#define LATNAV_FEATURE_CLONES
#endif

#if defined(__GNUC__)
//! Eight floats in a register (two SSE registers without AVX), GCC/Clang vector extensions; as
//! unaligned, aliasing memory access (the idiom of immintrin's __m256_u). Only used inside the
//! cloned functions, never passed or returned, so no ABI depends on AVX.
using Float8 = float __attribute__((vector_size(32), aligned(4), may_alias));
#define LATNAV_AT8(p) (*reinterpret_cast<const Float8*>(p))
#define LATNAV_STORE8(p, v) (*reinterpret_cast<Float8*>(p) = (v))
#endif

//! Most blur radii of one map that one vertical pass serves.
constexpr int kFusedRadii = 4;

//! The vertical pass for up to kFusedRadii radii of one map at once, so each input row is read
//! once for all of them: out[j] = w[j][0] row(y) + sum_{k <= radius[j]} w[j][k] (row(y - k) +
//! row(y + k)), rows[k] for k in [-maxRadius, maxRadius] (rows off the map point at zeros).
//! Blocks of 16 cells stay in registers over k, so each output is stored once.
LATNAV_FEATURE_CLONES
void verticalPass(const float* const* rows, int width, int n, const float* const* w, const int* radius,
                  float* const* out) {
  int maxRadius = 0;
  for (int j = 0; j < n; ++j) maxRadius = std::max(maxRadius, radius[j]);
  const float* centre = rows[0];
  int x = 0;
#if defined(__GNUC__)
  for (; x + 16 <= width; x += 16) {
    Float8 acc[kFusedRadii][2] = {};
    const Float8 c0 = LATNAV_AT8(centre + x), c1 = LATNAV_AT8(centre + x + 8);
    for (int j = 0; j < kFusedRadii; ++j)
      if (j < n) {
        acc[j][0] = w[j][0] * c0;
        acc[j][1] = w[j][0] * c1;
      }
    for (int k = 1; k <= maxRadius; ++k) {
      const float* lo = rows[-k] + x;
      const float* hi = rows[k] + x;
      const Float8 s0 = LATNAV_AT8(lo) + LATNAV_AT8(hi), s1 = LATNAV_AT8(lo + 8) + LATNAV_AT8(hi + 8);
      for (int j = 0; j < kFusedRadii; ++j)
        if (j < n && k <= radius[j]) {
          acc[j][0] += w[j][k] * s0;
          acc[j][1] += w[j][k] * s1;
        }
    }
    for (int j = 0; j < kFusedRadii; ++j)
      if (j < n) {
        LATNAV_STORE8(out[j] + x, acc[j][0]);
        LATNAV_STORE8(out[j] + x + 8, acc[j][1]);
      }
  }
#endif
  for (; x < width; ++x)
    for (int j = 0; j < n; ++j) {
      float acc = w[j][0] * centre[x];
      for (int k = 1; k <= radius[j]; ++k) acc += w[j][k] * (rows[-k][x] + rows[k][x]);
      out[j][x] = acc;
    }
}

//! out = min(1, w[0] in[x] + sum_k w[k] (in[x - k] + in[x + k])); `in` has `radius` zeros before
//! in[0] and after in[width - 1]. The min keeps rounding from leaving [0, 1].
LATNAV_FEATURE_CLONES
void horizontalPass(const float* in, int width, const float* w, int radius, float* __restrict out) {
  const float w0 = w[0];
  int x = 0;
#if defined(__GNUC__)
  const Float8 one = {1, 1, 1, 1, 1, 1, 1, 1};
  for (; x + 16 <= width; x += 16) {
    Float8 a0 = w0 * LATNAV_AT8(in + x), a1 = w0 * LATNAV_AT8(in + x + 8);
    for (int k = 1; k <= radius; ++k) {
      const float* l = in + x - k;
      const float* r = in + x + k;
      const float wk = w[k];
      a0 += wk * (LATNAV_AT8(l) + LATNAV_AT8(r));
      a1 += wk * (LATNAV_AT8(l + 8) + LATNAV_AT8(r + 8));
    }
    LATNAV_STORE8(out + x, a0 < one ? a0 : one);
    LATNAV_STORE8(out + x + 8, a1 < one ? a1 : one);
  }
#endif
  for (; x < width; ++x) {
    float acc = w0 * in[x];
    for (int k = 1; k <= radius; ++k) acc += w[k] * (in[x - k] + in[x + k]);
    out[x] = std::min(acc, 1.0f);
  }
}

struct CopyJob {
  std::size_t slot, map;
};
struct BlurJob {
  std::size_t slot, map;
  int radius;
  std::vector<float> half;  //!< weights for offsets 0..radius (the kernel is symmetric)
};

//! The blurs of one map, served by one vertical pass (at most kFusedRadii of them).
struct BlurGroup {
  std::size_t map;
  std::vector<std::size_t> jobs;  //!< indices into BuildPlan::blurs
};

struct BuildPlan {
  int width = 0, height = 0;
  std::size_t count = 0;
  std::vector<BlurGroup> groups;
  std::vector<const std::uint8_t*> planes;  //!< per map, row-major, nonzero = present; nullptr: all 0
  std::vector<CopyJob> copies;
  std::vector<BlurJob> blurs;
  std::optional<std::size_t> biasSlot;
  int maxRadius = 0;
};

//! Transposes `cells` cells of `count` feature rows (row f at rows + f * stride) into the
//! cell-major output, which it writes in order.
void interleaveScalar(const float* rows, std::size_t stride, std::size_t cells, std::size_t count, float* dst) {
  for (std::size_t x = 0; x < cells; ++x, dst += count)
    for (std::size_t f = 0; f < count; ++f) dst[f] = rows[f * stride + x];
}

#if defined(__x86_64__) && defined(__GNUC__)
//! The same in 8 x 8 and 4 x 4 register tiles of 8 cells, staged in `tile` (8 * count floats,
//! 32-byte aligned, in L1) and streamed out with non-temporal stores when the output is aligned:
//! the 84 MB result is never read back by the build, so fetching its lines first would only
//! double the memory traffic.
__attribute__((target("avx2"))) void interleaveAvx2(const float* rows, std::size_t width, std::size_t count, float* dst,
                                                    float* tile) {
  const bool stream = reinterpret_cast<std::uintptr_t>(dst) % 32 == 0;  // then every 8-cell block is
  std::size_t x = 0;
  for (; x + 8 <= width; x += 8) {
    float* o = stream ? tile : dst + x * count;
    std::size_t f = 0;
    for (; f + 8 <= count; f += 8) {
      const float* p = rows + f * width + x;
      const __m256 r0 = _mm256_loadu_ps(p), r1 = _mm256_loadu_ps(p + width), r2 = _mm256_loadu_ps(p + 2 * width),
                   r3 = _mm256_loadu_ps(p + 3 * width), r4 = _mm256_loadu_ps(p + 4 * width),
                   r5 = _mm256_loadu_ps(p + 5 * width), r6 = _mm256_loadu_ps(p + 6 * width),
                   r7 = _mm256_loadu_ps(p + 7 * width);
      const __m256 t0 = _mm256_unpacklo_ps(r0, r1), t1 = _mm256_unpackhi_ps(r0, r1), t2 = _mm256_unpacklo_ps(r2, r3),
                   t3 = _mm256_unpackhi_ps(r2, r3), t4 = _mm256_unpacklo_ps(r4, r5), t5 = _mm256_unpackhi_ps(r4, r5),
                   t6 = _mm256_unpacklo_ps(r6, r7), t7 = _mm256_unpackhi_ps(r6, r7);
      const __m256 s0 = _mm256_shuffle_ps(t0, t2, 0x44), s1 = _mm256_shuffle_ps(t0, t2, 0xEE),
                   s2 = _mm256_shuffle_ps(t1, t3, 0x44), s3 = _mm256_shuffle_ps(t1, t3, 0xEE),
                   s4 = _mm256_shuffle_ps(t4, t6, 0x44), s5 = _mm256_shuffle_ps(t4, t6, 0xEE),
                   s6 = _mm256_shuffle_ps(t5, t7, 0x44), s7 = _mm256_shuffle_ps(t5, t7, 0xEE);
      _mm256_storeu_ps(o + 0 * count + f, _mm256_permute2f128_ps(s0, s4, 0x20));
      _mm256_storeu_ps(o + 1 * count + f, _mm256_permute2f128_ps(s1, s5, 0x20));
      _mm256_storeu_ps(o + 2 * count + f, _mm256_permute2f128_ps(s2, s6, 0x20));
      _mm256_storeu_ps(o + 3 * count + f, _mm256_permute2f128_ps(s3, s7, 0x20));
      _mm256_storeu_ps(o + 4 * count + f, _mm256_permute2f128_ps(s0, s4, 0x31));
      _mm256_storeu_ps(o + 5 * count + f, _mm256_permute2f128_ps(s1, s5, 0x31));
      _mm256_storeu_ps(o + 6 * count + f, _mm256_permute2f128_ps(s2, s6, 0x31));
      _mm256_storeu_ps(o + 7 * count + f, _mm256_permute2f128_ps(s3, s7, 0x31));
    }
    for (; f + 4 <= count; f += 4) {
      for (std::size_t half = 0; half < 8; half += 4) {
        const float* p = rows + f * width + x + half;
        __m128 r0 = _mm_loadu_ps(p), r1 = _mm_loadu_ps(p + width), r2 = _mm_loadu_ps(p + 2 * width),
               r3 = _mm_loadu_ps(p + 3 * width);
        _MM_TRANSPOSE4_PS(r0, r1, r2, r3);
        float* q = o + half * count + f;
        _mm_storeu_ps(q, r0);
        _mm_storeu_ps(q + count, r1);
        _mm_storeu_ps(q + 2 * count, r2);
        _mm_storeu_ps(q + 3 * count, r3);
      }
    }
    for (; f < count; ++f)
      for (std::size_t i = 0; i < 8; ++i) o[i * count + f] = rows[f * width + x + i];
    if (stream) {
      float* d = dst + x * count;  // 8 * count floats, a multiple of 8, 32-byte aligned
      for (std::size_t j = 0; j < 8 * count; j += 8) _mm256_stream_ps(d + j, _mm256_load_ps(tile + j));
    }
  }
  interleaveScalar(rows + x, width, width - x, count, dst + x * count);  // the last width % 8 cells
}

bool hasAvx2() {
  static const bool yes = __builtin_cpu_supports("avx2");
  return yes;
}
#endif

//! `tile`: scratch of 8 * count floats, 32-byte aligned.
void interleave(const float* rows, std::size_t width, std::size_t count, float* dst, float* tile) {
#if defined(__x86_64__) && defined(__GNUC__)
  if (hasAvx2()) return interleaveAvx2(rows, width, count, dst, tile);
#endif
  (void)tile;
  interleaveScalar(rows, width, width, count, dst);
}

//! Orders the streamed (non-temporal) stores before the stack is handed to another thread.
void finishStores() {
#if defined(__x86_64__) && defined(__GNUC__)
  _mm_sfence();
#endif
}

//! Builds rows [y0, y1) into the cell-major output. Scratch is allocated once per call, nothing in
//! the row loop: per map a ring of the 2 maxRadius + 1 input rows around y as floats (each input
//! row is converted once), zero-padded rows for the vertical passes' results, one row per feature
//! and the tile for the transpose.
void buildRows(const BuildPlan& plan, int y0, int y1, float* out) {
  const int w = plan.width, h = plan.height;
  const std::size_t uw = static_cast<std::size_t>(w);
  const std::size_t count = plan.count;
  const int rmax = plan.maxRadius;
  const std::size_t ringRows = static_cast<std::size_t>(2 * rmax + 1);
  const std::size_t maps = plan.planes.size();
  std::vector<float> ring(maps * ringRows * uw, 0.0f);
  std::vector<const float*> window(maps * ringRows, nullptr);  // per map: rows y - rmax .. y + rmax
  const std::vector<float> zeros(uw, 0.0f);                    // rows off the map
  // One zero-padded row per fused radius: the horizontal pass reads past both ends.
  const std::size_t padded = uw + 2 * static_cast<std::size_t>(rmax);
  std::vector<float> vertical(kFusedRadii * padded, 0.0f);  // zero margins stay zero
  std::vector<float> rows(count * uw, 0.0f);
  std::vector<float> tileStorage(8 * count + 8, 0.0f);
  float* tile = tileStorage.data();
  while (reinterpret_cast<std::uintptr_t>(tile) % 32 != 0) ++tile;  // floats are 4-byte aligned
  if (plan.biasSlot) std::fill_n(rows.data() + *plan.biasSlot * uw, uw, 1.0f);
  const int ringSize = static_cast<int>(ringRows);
  const auto slotOf = [&](int row) { return static_cast<std::size_t>((row % ringSize + ringSize) % ringSize); };
  const auto load = [&](std::size_t m, int row) {
    float* dst = ring.data() + (m * ringRows + slotOf(row)) * uw;
    if (!plan.planes[m]) return;  // an absent map: the ring stays zero
    const std::uint8_t* src = plan.planes[m] + static_cast<std::size_t>(row) * uw;
    for (std::size_t x = 0; x < uw; ++x) dst[x] = src[x] != 0 ? 1.0f : 0.0f;
  };
  for (std::size_t m = 0; m < maps; ++m)
    for (int row = std::max(0, y0 - rmax); row < std::min(h, y0 + rmax); ++row) load(m, row);

  for (int y = y0; y < y1; ++y) {
    for (std::size_t m = 0; m < maps; ++m) {
      if (y + rmax < h) load(m, y + rmax);
      for (int k = -rmax; k <= rmax; ++k) {
        const int row = y + k;
        window[m * ringRows + static_cast<std::size_t>(k + rmax)] =
            row >= 0 && row < h ? ring.data() + (m * ringRows + slotOf(row)) * uw : zeros.data();
      }
    }
    for (const CopyJob& c : plan.copies)
      std::copy_n(window[c.map * ringRows + static_cast<std::size_t>(rmax)], uw, rows.data() + c.slot * uw);
    for (const BlurGroup& g : plan.groups) {
      const float* weights[kFusedRadii];
      int radii[kFusedRadii];
      float* outs[kFusedRadii];
      const int n = static_cast<int>(g.jobs.size());
      for (int j = 0; j < n; ++j) {
        const BlurJob& b = plan.blurs[g.jobs[static_cast<std::size_t>(j)]];
        weights[j] = b.half.data();
        radii[j] = b.radius;
        outs[j] = vertical.data() + static_cast<std::size_t>(j) * padded + static_cast<std::size_t>(rmax);
      }
      verticalPass(window.data() + g.map * ringRows + static_cast<std::size_t>(rmax), w, n, weights, radii, outs);
      for (int j = 0; j < n; ++j) {
        const BlurJob& b = plan.blurs[g.jobs[static_cast<std::size_t>(j)]];
        horizontalPass(outs[j], w, b.half.data(), b.radius, rows.data() + b.slot * uw);
      }
    }
    interleave(rows.data(), uw, count, out + static_cast<std::size_t>(y) * uw * count, tile);
  }
  finishStores();
}

}  // namespace

// ---------------------------------------------------------------------------------------------

namespace detail {

float* allocateFeatureValues(std::size_t n) {
  if (n > std::numeric_limits<std::size_t>::max() / sizeof(float)) throw std::bad_alloc();
  const std::size_t bytes = n * sizeof(float);
  if (bytes < kHugePageBytes) return static_cast<float*>(::operator new(bytes));
  const std::size_t rounded = (bytes + kHugePageBytes - 1) / kHugePageBytes * kHugePageBytes;
  void* p = std::aligned_alloc(kHugePageBytes, rounded);
  if (!p) throw std::bad_alloc();
  ::madvise(p, rounded, MADV_HUGEPAGE);  // a hint: fewer page faults on the first write
  return static_cast<float*>(p);
}

void freeFeatureValues(float* p, std::size_t n) noexcept {
  if (n * sizeof(float) < kHugePageBytes)
    ::operator delete(p);
  else
    std::free(p);
}

}  // namespace detail

const char* toString(FeatureKind kind) {
  switch (kind) {
    case FeatureKind::Binary:
      return "binary";
    case FeatureKind::Blurred:
      return "feature";
    case FeatureKind::Bias:
      return "bias";
  }
  return "feature";
}

int gaussianKernelRadius(double radius_cells) {
  const double sigma = radius_cells / 2.0;
  return std::max(1, static_cast<int>(std::ceil(3.0 * sigma - 1e-9)));
}

std::vector<double> gaussianKernel(double radius_cells) {
  const double sigma = radius_cells / 2.0;
  const int r = gaussianKernelRadius(radius_cells);
  std::vector<double> w(static_cast<std::size_t>(2 * r + 1));
  double sum = 0.0;
  for (int k = -r; k <= r; ++k) {
    const double v = std::exp(-0.5 * (k * k) / (sigma * sigma));
    w[static_cast<std::size_t>(k + r)] = v;
    sum += v;
  }
  for (double& v : w) v /= sum;
  return w;
}

core::Grid<float> gaussianBlur(const core::Grid<float>& input, double radius_cells) {
  const core::GridGeometry& g = input.geometry();
  const std::vector<double> k = gaussianKernel(radius_cells);
  const int r = gaussianKernelRadius(radius_cells);
  const int w = g.width, h = g.height;
  core::Grid<float> tmp(g, 0.0f), out(g, 0.0f);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      double s = 0.0;
      for (int d = std::max(-r, -x); d <= std::min(r, w - 1 - x); ++d) s += k[d + r] * input(x + d, y);
      tmp(x, y) = static_cast<float>(s);
    }
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      double s = 0.0;
      for (int d = std::max(-r, -y); d <= std::min(r, h - 1 - y); ++d) s += k[d + r] * tmp(x, y + d);
      out(x, y) = static_cast<float>(s);
    }
  return out;
}

// ---------------------------------------------------------------------------------------------
// FeatureSet

core::Expected<FeatureSet> FeatureSet::parse(const std::string& yamlText, const std::string& file) {
  auto parsed = core::parseYaml(yamlText, file);
  if (!parsed) return parsed.error();
  const YAML::Node root = *parsed;
  try {
    return parseRoot(root, file);
  } catch (const YAML::Exception& e) {  // ParamReader catches conversions; this is the backstop
    return core::makeError(file + ":" + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
}

core::Expected<FeatureSet> FeatureSet::load(const std::string& path) {
  auto text = core::readFile(path);
  if (!text) return text.error();
  return parse(*text, path);
}

std::vector<std::string> FeatureSet::featureNames() const {
  std::vector<std::string> out;
  for (const FeatureMapSpec& m : maps) {
    if (m.includeMap) out.push_back(m.source);
    for (const double r : m.radii) out.push_back(blurName(m, r));
  }
  if (bias) out.emplace_back(kBiasName);
  return out;
}

std::size_t FeatureSet::featureCount() const {
  std::size_t n = bias ? 1 : 0;
  for (const FeatureMapSpec& m : maps) n += (m.includeMap ? 1 : 0) + m.radii.size();
  return n;
}

std::vector<std::string> FeatureSet::sources() const {
  std::vector<std::string> out;
  for (const FeatureMapSpec& m : maps) out.push_back(m.source);
  return out;
}

core::Status FeatureSet::validate() const {
  const std::string label = setLabel(*this);
  if (name.empty()) return core::makeError(label + ": the feature set needs a name");
  if (maps.empty()) return core::makeError(label + ": the feature set has no maps");
  std::set<std::string> names;
  for (std::size_t i = 0; i < maps.size(); ++i) {
    const FeatureMapSpec& m = maps[i];
    const std::string where = label + ": maps[" + std::to_string(i) + "]";
    if (!isIdentifier(m.source) || m.source == kBiasName)
      return core::makeError(where + ".source: expected a map name of letters, digits, '_' or '-', not 'bias', got '" +
                             m.source + "'");
    if (!radiiOk(m.radii, m.radiiInMeters ? std::numeric_limits<double>::max() : kMaxBlurRadiusCells)) {
      std::string list;
      for (const double r : m.radii) list += (list.empty() ? "" : ", ") + shortest(r);
      return core::makeError(where + (m.radiiInMeters ? ".radii_m" : ".radii") + ": expected distinct radii > 0" +
                             (m.radiiInMeters ? "" : " and <= " + shortest(kMaxBlurRadiusCells)) + ", got [" + list +
                             "]");
    }
    if (!m.includeMap && m.radii.empty())
      return core::makeError(where + ": map '" + m.source + "' gives no feature (no map, no radii)");
    std::vector<std::string> mine;
    if (m.includeMap) mine.push_back(m.source);
    for (const double r : m.radii) mine.push_back(blurName(m, r));
    for (const std::string& n : mine)
      if (!names.insert(n).second) return core::makeError(where + ": feature '" + n + "' appears twice");
  }
  return core::Ok{};
}

core::Expected<std::vector<FeatureInfo>> FeatureSet::resolve(double resolution_m) const {
  if (auto s = validate(); !s) return s.error();
  if (!std::isfinite(resolution_m) || !(resolution_m > 0))
    return core::makeError(setLabel(*this) + ": expected a grid resolution > 0 m/cell, got " + shortest(resolution_m));
  std::vector<FeatureInfo> out;
  for (std::size_t i = 0; i < maps.size(); ++i) {
    const FeatureMapSpec& m = maps[i];
    if (m.includeMap) out.push_back({m.source, FeatureKind::Binary, m.source, 0.0});
    for (const double r : m.radii) {
      const double cells = m.radiiInMeters ? r / resolution_m : r;
      if (!(cells > 0) || cells > kMaxBlurRadiusCells)
        return core::makeError(setLabel(*this) + ": maps[" + std::to_string(i) + "].radii_m: " + shortest(r) +
                               " m is " + shortest(cells) + " cells at " + shortest(resolution_m) +
                               " m/cell; expected at most " + shortest(kMaxBlurRadiusCells) + " cells");
      out.push_back({blurName(m, r), FeatureKind::Blurred, m.source, cells});
    }
  }
  if (bias) out.push_back({kBiasName, FeatureKind::Bias, "", 0.0});
  return out;
}

// ---------------------------------------------------------------------------------------------
// FeatureStack

FeatureStack::FeatureStack(core::GridGeometry geometry, std::vector<FeatureInfo> features, Uninitialised)
    : geometry_(geometry), features_(std::move(features)) {
  values_.resize(geometry_.cellCount() * features_.size());
}

FeatureStack::FeatureStack(core::GridGeometry geometry, std::vector<FeatureInfo> features)
    : FeatureStack(geometry, std::move(features), Uninitialised{}) {
  std::fill(values_.begin(), values_.end(), 0.0f);
}

std::vector<std::string> FeatureStack::names() const {
  std::vector<std::string> out;
  out.reserve(features_.size());
  for (const FeatureInfo& f : features_) out.push_back(f.name);
  return out;
}

std::optional<std::size_t> FeatureStack::indexOf(const std::string& name) const {
  for (std::size_t i = 0; i < features_.size(); ++i)
    if (features_[i].name == name) return i;
  return std::nullopt;
}

core::Grid<float> FeatureStack::featureGrid(std::size_t feature) const {
  core::Grid<float> g(geometry_, 0.0f);
  const std::size_t n = count();
  if (feature >= n) return g;
  const float* src = values_.data() + feature;
  for (std::size_t i = 0; i < g.size(); ++i) g[i] = src[i * n];
  return g;
}

std::optional<core::Grid<float>> FeatureStack::featureGrid(const std::string& name) const {
  const auto i = indexOf(name);
  if (!i) return std::nullopt;
  return featureGrid(*i);
}

core::Expected<io::LayerStack> FeatureStack::toLayerStack() const {
  io::LayerStack out(geometry_);
  for (std::size_t i = 0; i < features_.size(); ++i) {
    const FeatureInfo& f = features_[i];
    if (auto s = out.add({f.name, toString(f.kind), "1"}, featureGrid(i)); !s) return s.error();
    if (f.kind == FeatureKind::Blurred) {
      out.metadata["feature." + f.name + ".source"] = f.source;
      out.metadata["feature." + f.name + ".radius_cells"] = shortest(f.radius_cells);
    }
  }
  if (!setName.empty()) out.metadata["feature_set"] = setName;
  out.metadata["feature_count"] = std::to_string(features_.size());
  out.metadata["feature_blur"] = kBlurDescription;
  return out;
}

core::Expected<FeatureStack> FeatureStack::fromLayerStack(const io::LayerStack& stack) {
  std::vector<FeatureInfo> infos;
  std::vector<const core::Grid<float>*> grids;
  for (const io::LayerInfo& l : stack.layers()) {
    FeatureInfo f;
    f.name = l.name;
    if (l.type == toString(FeatureKind::Binary)) {
      f.kind = FeatureKind::Binary;
      f.source = l.name;
    } else if (l.type == toString(FeatureKind::Blurred)) {
      f.kind = FeatureKind::Blurred;
      const auto src = stack.metadata.find("feature." + l.name + ".source");
      const auto rad = stack.metadata.find("feature." + l.name + ".radius_cells");
      if (src != stack.metadata.end()) {
        f.source = src->second;
      } else if (const auto at = l.name.rfind(kBlurInfix); at != std::string::npos) {
        f.source = l.name.substr(0, at);
      }
      if (rad != stack.metadata.end()) {
        const char* b = rad->second.data();
        const auto r = std::from_chars(b, b + rad->second.size(), f.radius_cells);
        if (r.ec != std::errc() || r.ptr != b + rad->second.size() || !(f.radius_cells > 0))
          return core::makeError("feature stack: metadata feature." + l.name +
                                 ".radius_cells: expected a radius > 0 "
                                 "in cells, got '" +
                                 rad->second + "'");
      }
    } else if (l.type == toString(FeatureKind::Bias)) {
      f.kind = FeatureKind::Bias;
    } else {
      continue;
    }
    infos.push_back(std::move(f));
    grids.push_back(stack.find(l.name));
  }
  if (infos.empty()) {
    std::string types;
    for (const io::LayerInfo& l : stack.layers()) types += (types.empty() ? "" : ", ") + l.name + " (" + l.type + ")";
    return core::makeError("feature stack: no layer of type binary, feature or bias in the layer stack (layers: " +
                           (types.empty() ? std::string("none") : types) + ")");
  }
  FeatureStack out(stack.geometry(), std::move(infos), Uninitialised{});
  const std::size_t n = out.count();
  for (std::size_t f = 0; f < n; ++f) {
    const core::Grid<float>& g = *grids[f];
    float* dst = out.values_.data() + f;
    for (std::size_t i = 0; i < g.size(); ++i) dst[i * n] = g[i];
  }
  if (const auto it = stack.metadata.find("feature_set"); it != stack.metadata.end()) out.setName = it->second;
  return out;
}

// ---------------------------------------------------------------------------------------------
// Building

core::Status rebuildFeatureStack(FeatureStack& stack, const FeatureSet& set, const BinaryMaps& maps,
                                 const BuildOptions& options) {
  const std::string label = setLabel(set);
  // Geometry: the first map the set uses; every other one must agree.
  const core::Grid<std::uint8_t>* first = nullptr;
  std::string firstName;
  std::vector<std::string> missing;
  for (const std::string& s : set.sources()) {
    const auto it = maps.find(s);
    if (it == maps.end()) {
      missing.push_back(s);
      continue;
    }
    if (!first) {
      first = &it->second;
      firstName = s;
    } else if (!(it->second.geometry() == first->geometry())) {
      const auto describe = [](const core::GridGeometry& g) {
        return std::to_string(g.width) + " x " + std::to_string(g.height) + " cells at " + shortest(g.resolution_m) +
               " m/cell, origin (" + shortest(g.origin.x) + ", " + shortest(g.origin.y) + ")";
      };
      return core::makeError(label + ": map '" + s + "' is " + describe(it->second.geometry()) + " but map '" +
                             firstName + "' is " + describe(first->geometry()) + "; all maps need one geometry");
    }
  }
  if (!missing.empty() && (!options.missingMapsEmpty || !first)) {
    std::string miss, have;
    for (const auto& m : missing) miss += (miss.empty() ? "" : ", ") + m;
    for (const auto& [k, v] : maps) have += (have.empty() ? "" : ", ") + k;
    return core::makeError(label + ": missing binary map(s) " + miss +
                           " (given: " + (have.empty() ? std::string("none") : have) + ")");
  }
  const core::GridGeometry geo = first->geometry();
  if (geo.width < 1 || geo.height < 1 || first->size() != geo.cellCount())
    return core::makeError(label + ": map '" + firstName + "' has no cells");

  auto infos = set.resolve(geo.resolution_m);
  if (!infos) return infos.error();

  BuildPlan plan;
  plan.width = geo.width;
  plan.height = geo.height;
  plan.count = infos->size();
  std::map<std::string, std::size_t> planeOf;
  for (const std::string& src : set.sources()) {
    planeOf[src] = plan.planes.size();
    const auto it = maps.find(src);
    if (it != maps.end() && it->second.size() != geo.cellCount())
      return core::makeError(label + ": map '" + src + "' has " + std::to_string(it->second.size()) + " values for " +
                             std::to_string(geo.cellCount()) + " cells");
    plan.planes.push_back(it == maps.end() ? nullptr : it->second.data());
  }
  for (std::size_t slot = 0; slot < infos->size(); ++slot) {
    const FeatureInfo& f = (*infos)[slot];
    switch (f.kind) {
      case FeatureKind::Binary:
        plan.copies.push_back({slot, planeOf.at(f.source)});
        break;
      case FeatureKind::Blurred: {
        const std::vector<double> k = gaussianKernel(f.radius_cells);
        const int r = gaussianKernelRadius(f.radius_cells);
        BlurJob b{slot, planeOf.at(f.source), r, {}};
        for (int i = 0; i <= r; ++i) b.half.push_back(static_cast<float>(k[static_cast<std::size_t>(r + i)]));
        plan.maxRadius = std::max(plan.maxRadius, r);
        const auto group = std::find_if(plan.groups.begin(), plan.groups.end(), [&](const BlurGroup& g) {
          return g.map == b.map && g.jobs.size() < static_cast<std::size_t>(kFusedRadii);
        });
        if (group == plan.groups.end())
          plan.groups.push_back({b.map, {plan.blurs.size()}});
        else
          group->jobs.push_back(plan.blurs.size());
        plan.blurs.push_back(std::move(b));
        break;
      }
      case FeatureKind::Bias:
        plan.biasSlot = slot;
        break;
    }
  }

  // Every value is written below, so reused storage needs no clearing.
  if (stack.geometry_ == geo && stack.values_.size() == geo.cellCount() * infos->size()) {
    stack.features_ = std::move(*infos);
  } else {
    stack = FeatureStack(geo, std::move(*infos), FeatureStack::Uninitialised{});
  }
  stack.setName = set.name;
  int threads = options.threads;
  if (threads <= 0) threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  threads = std::clamp(threads, 1, std::min(kMaxBuildThreads, geo.height));
  float* values = stack.values_.data();
  if (threads == 1) {
    buildRows(plan, 0, geo.height, values);
  } else {
    std::vector<std::thread> pool;
    pool.reserve(static_cast<std::size_t>(threads));
    for (int t = 0; t < threads; ++t) {
      const int y0 = static_cast<int>(static_cast<long long>(geo.height) * t / threads);
      const int y1 = static_cast<int>(static_cast<long long>(geo.height) * (t + 1) / threads);
      pool.emplace_back([&plan, y0, y1, values] { buildRows(plan, y0, y1, values); });
    }
    for (std::thread& t : pool) t.join();
  }
  return core::Ok{};
}

core::Expected<FeatureStack> buildFeatureStack(const FeatureSet& set, const BinaryMaps& maps,
                                               const BuildOptions& options) {
  FeatureStack out;
  if (auto s = rebuildFeatureStack(out, set, maps, options); !s) return s.error();
  return out;
}

core::Grid<std::uint8_t> binaryFromLayer(const core::Grid<float>& layer, float threshold) {
  core::Grid<std::uint8_t> out(layer.geometry(), 0);
  for (std::size_t i = 0; i < layer.size(); ++i) out[i] = layer[i] >= threshold ? 1 : 0;  // NaN compares false
  return out;
}

// ---------------------------------------------------------------------------------------------
// Pictures

namespace {

//! BGR. The paper's colours first: obstacle black, road gold, grass green, avoidance red.
std::optional<Bgr> knownColour(const std::string& source) {
  struct Named {
    const char* name;
    Bgr colour;
  };
  static const Named kKnown[] = {
      {"obstacle", {0, 0, 0}},     {"road", {0, 215, 255}},       {"grass", {34, 139, 34}}, {"avoidance", {0, 0, 230}},
      {"building", {160, 90, 70}}, {"gravel", {140, 170, 190}},   {"dirt", {70, 110, 150}}, {"tree", {0, 90, 0}},
      {"water", {220, 120, 30}},   {"sidewalk", {200, 200, 200}},
  };
  for (const Named& n : kKnown)
    if (source == n.name) return n.colour;
  return std::nullopt;
}

}  // namespace

Bgr featureColour(const std::string& source, std::size_t otherIndex) {
  static const Bgr kPalette[] = {{200, 60, 150}, {190, 190, 0}, {0, 140, 255},   {160, 60, 230},
                                 {0, 128, 128},  {128, 128, 0}, {170, 150, 255}, {128, 0, 0}};
  if (const auto c = knownColour(source)) return *c;
  return kPalette[otherIndex % (sizeof(kPalette) / sizeof(kPalette[0]))];
}

core::Status writeFeatureMapPng(const BinaryMaps& maps, const std::string& path, int scale) {
  if (maps.empty()) return core::makeError(path + ": no binary maps to draw");
  if (scale < 1 || scale > 64)
    return core::makeError(path + ": expected a scale of 1 to 64 pixels per cell, got " + std::to_string(scale));
  const std::string ext = std::filesystem::path(path).extension().string();
  if (ext.empty()) return core::makeError(path + ": the picture needs an extension (.png)");
  const core::GridGeometry& geo = maps.begin()->second.geometry();
  for (const auto& [name, grid] : maps)
    if (!(grid.geometry() == geo) || grid.size() != geo.cellCount())
      return core::makeError(path + ": map '" + name + "' is not on the geometry of map '" + maps.begin()->first + "'");
  // Drawing order: terrain and other maps, then avoidance, then obstacles on top.
  std::vector<std::pair<const core::Grid<std::uint8_t>*, Bgr>> order;
  std::size_t other = 0;
  for (const auto& [name, grid] : maps)
    if (name != "obstacle" && name != "avoidance")
      order.emplace_back(&grid, knownColour(name) ? *knownColour(name) : featureColour(name, other++));
  if (const auto it = maps.find("avoidance"); it != maps.end())
    order.emplace_back(&it->second, featureColour("avoidance"));
  if (const auto it = maps.find("obstacle"); it != maps.end())
    order.emplace_back(&it->second, featureColour("obstacle"));

  cv::Mat image(geo.height * scale, geo.width * scale, CV_8UC3, cv::Scalar(255, 255, 255));
  for (int y = 0; y < geo.height; ++y)
    for (int x = 0; x < geo.width; ++x) {
      const Bgr* colour = nullptr;
      const std::size_t i = geo.index(x, y);
      for (const auto& [grid, c] : order)
        if ((*grid)[i]) colour = &c;
      if (!colour) continue;
      const int row0 = (geo.height - 1 - y) * scale;  // row 0 = top of the map
      for (int dy = 0; dy < scale; ++dy) {
        auto* px = image.ptr<cv::Vec3b>(row0 + dy) + x * scale;
        for (int dx = 0; dx < scale; ++dx) px[dx] = cv::Vec3b(colour->b, colour->g, colour->r);
      }
    }
  // Pictures big enough for it get a legend of the maps' colours; every one a scale bar.
  const PictureView view{image.cols, image.rows, image.ptr<std::uint8_t>(0), image.step[0]};
  if (image.cols >= 300 && image.rows >= 200) {
    std::vector<LegendEntry> legend;
    other = 0;
    for (const auto& [name, grid] : maps) {
      const Bgr c = name == "obstacle" || name == "avoidance" ? featureColour(name)
                    : knownColour(name)                       ? *knownColour(name)
                                                              : featureColour(name, other++);
      legend.push_back({name, c.b, c.g, c.r, Swatch::Patch});
    }
    drawLegend(view, legend, {Corner::TopRight});
  }
  drawScaleBar(view, scale / geo.resolution_m);
  std::vector<unsigned char> bytes;
  try {
    if (!cv::imencode(ext, image, bytes)) return core::makeError(path + ": OpenCV cannot encode a " + ext + " picture");
  } catch (const cv::Exception& e) {
    return core::makeError(path + ": cannot encode the picture: " + e.what());
  }
  return core::writeFileAtomic(path, std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
}

core::Status writeFeatureMapPng(const FeatureStack& stack, const std::string& path, int scale) {
  BinaryMaps maps;
  for (std::size_t f = 0; f < stack.count(); ++f) {
    const FeatureInfo& info = stack.info()[f];
    if (info.kind != FeatureKind::Binary) continue;
    maps.emplace(info.source, binaryFromLayer(stack.featureGrid(f)));
  }
  if (maps.empty()) return core::makeError(path + ": the feature stack has no binary maps to draw");
  return writeFeatureMapPng(maps, path, scale);
}

}  // namespace latnav::perception
