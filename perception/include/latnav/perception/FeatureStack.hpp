#pragma once
//! Environment feature maps (paper §3.2): a behaviour's FeatureSet (which binary maps, blurred at
//! which radii, plus a bias) and the FeatureStack built from it: one feature vector per cell, the
//! input of the MaxEnt IOC learner and of the reward layer R = theta^T phi.
//!
//!   FeatureSet set = FeatureSet::load("features/standard.yaml").value();
//!   FeatureStack stack = buildFeatureStack(set, {{"road", road}, {"grass", grass}, ...}).value();
//!   const float* phi = stack.features(cellIndex);   // stack.count() floats: road, road_blur1, ...
//!
//! Feature order and names: for each map of the set, in file order, the binary map itself
//! (named after its source, e.g. "road") when include_map is true (the default, as in the paper's
//! feature vectors), then one blurred copy per radius in the order given ("road_blur3" for radii in
//! cells, "road_blur0.5m" for radii_m in metres, so a behaviour's weights do not depend on the
//! grid resolution); last "bias", constant 1, when bias is true (the default). The paper's sets:
//! edge of road 10 features, covert 10, standard 21 (4 maps + 16 blurred copies + bias).
//!
//! Blur (Euclidean, not the paper's Manhattan blur): for a radius of r cells, a Gaussian with
//! sigma = r / 2 cells, sampled at integer offsets, truncated at R = ceil(3 sigma) cells and
//! normalised so that its (2R+1) x (2R+1) weights sum to 1. The 2D kernel is the outer product of
//! the normalised 1D kernel with itself, so weight(dx, dy) = g(dx) g(dy) is a function of
//! dx^2 + dy^2 only (isotropic) and the blur runs as two 1D passes. Cells off the map count as
//! absent (0): a blurred value is the weighted fraction of the neighbourhood that has the feature,
//! in [0, 1], and is lower near the map's edges. The support is the square |dx|, |dy| <= R; its
//! corners (4.2 sigma away or more) carry weights below exp(-9) of the centre's. Weights are
//! computed in double, applied in float; float rounding above 1 is clamped to 1.
//!
//! FeatureSet YAML (strict: unknown keys, repeated keys and bad values are errors that name the
//! file, line and key):
//!
//!   name: edge_of_road            # required, the behaviour's feature set name
//!   description: ...              # optional, free text
//!   bias: true                    # optional, default true: append the constant feature "bias"
//!   maps:                         # required, at least one; sources unique
//!     - source: road              # required: the binary map's name ([A-Za-z0-9_-], not "bias")
//!       radii: [3, 6]             # blur radii in cells, each in (0, 256]; or
//!       # radii_m: [0.3, 0.6]     # blur radii in metres (converted with the grid's resolution)
//!       include_map: true         # optional, default true: the unblurred map is a feature too
#include <cstddef>
#include <cstdint>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "latnav/core/Expected.hpp"
#include "latnav/core/Grid.hpp"

namespace latnav::io {
class LayerStack;
}

namespace latnav::perception {

//! Binary occupancy maps by name: 0 absent, anything else present. All on one geometry.
using BinaryMaps = std::map<std::string, core::Grid<std::uint8_t>>;

//! Largest blur radius accepted [cells] (a 769 x 769 kernel); larger is almost surely a unit error.
inline constexpr double kMaxBlurRadiusCells = 256.0;

//! One binary map of a feature set and its blurred copies.
struct FeatureMapSpec {
  std::string source;          //!< the binary map's name (obstacle, road, grass, avoidance, ...)
  std::vector<double> radii;   //!< blur radii, [cells] or [m] (radiiInMeters)
  bool radiiInMeters = false;  //!< read from radii_m
  bool includeMap = true;      //!< the unblurred binary map is a feature itself
};

enum class FeatureKind { Binary, Blurred, Bias };
const char* toString(FeatureKind kind);  //!< "binary", "feature" (blurred), "bias": LayerStack types

//! One feature (one component of the per-cell vector).
struct FeatureInfo {
  std::string name;  //!< e.g. "road", "road_blur3", "bias"
  FeatureKind kind = FeatureKind::Binary;
  std::string source;         //!< the binary map it comes from; empty for the bias
  double radius_cells = 0.0;  //!< blur radius [cells] (Blurred only)
  bool operator==(const FeatureInfo&) const = default;
};

//! A behaviour's feature set. Behaviours sharing a set differ only by their weights.
struct FeatureSet {
  std::string name;
  std::string description;
  std::vector<FeatureMapSpec> maps;
  bool bias = true;
  std::string file;  //!< where it was loaded from ("" when built in code), for messages

  //! Reads and validates a feature set YAML file.
  static core::Expected<FeatureSet> load(const std::string& path);
  //! The same from YAML text; `file` names it in messages.
  static core::Expected<FeatureSet> parse(const std::string& yamlText, const std::string& file);

  //! Feature names in vector order (independent of the grid's resolution).
  std::vector<std::string> featureNames() const;
  std::size_t featureCount() const;
  //! The binary maps the set reads, in file order.
  std::vector<std::string> sources() const;
  //! Feature descriptions with radii in cells for a grid of this resolution [m/cell]. Errors: a
  //! radius in metres that gives more than kMaxBlurRadiusCells cells, a bad resolution.
  core::Expected<std::vector<FeatureInfo>> resolve(double resolution_m) const;
  //! Checks names, radii and uniqueness (what load checks after reading the keys).
  core::Status validate() const;
};

//! The normalised 1D Gaussian for a blur radius of r cells: 2R+1 weights for offsets -R..R,
//! sigma = r / 2, R = ceil(3 sigma), summing to 1 (computed in double).
std::vector<double> gaussianKernel(double radius_cells);
//! The truncation radius R = ceil(3 sigma) = ceil(1.5 r) [cells] of gaussianKernel(r).
int gaussianKernelRadius(double radius_cells);
//! Blurs a grid with gaussianKernel(radius) along x then y, zero outside the grid (values need
//! not be binary; binary input gives values in [0, 1]).
core::Grid<float> gaussianBlur(const core::Grid<float>& input, double radius_cells);

struct BuildOptions {
  //! A map the set needs but `maps` lacks is all zeros (e.g. no zones of danger known yet)
  //! instead of an error.
  bool missingMapsEmpty = false;
  //! Threads that build rows in parallel; 0: one per hardware thread (at most 16).
  int threads = 1;
};

namespace detail {
//! Storage for feature values: large blocks are 2 MB aligned and asked for transparent huge pages.
float* allocateFeatureValues(std::size_t n);
void freeFeatureValues(float* p, std::size_t n) noexcept;

//! An allocator whose resize leaves floats uninitialised: the builder writes every value once, so
//! zero-filling 84 MB first would cost as much as a third of the build.
template <typename T>
struct DefaultInitAllocator {
  static_assert(sizeof(T) == sizeof(float) && alignof(T) == alignof(float));
  using value_type = T;
  DefaultInitAllocator() = default;
  template <typename U>
  DefaultInitAllocator(const DefaultInitAllocator<U>&) noexcept {}  // NOLINT: rebinding
  T* allocate(std::size_t n) { return reinterpret_cast<T*>(allocateFeatureValues(n)); }
  void deallocate(T* p, std::size_t n) noexcept { freeFeatureValues(reinterpret_cast<float*>(p), n); }
  template <typename U>
  void construct(U* p) noexcept {
    ::new (static_cast<void*>(p)) U;
  }
  template <typename U, typename... Args>
  void construct(U* p, Args&&... args) {
    ::new (static_cast<void*>(p)) U(static_cast<Args&&>(args)...);
  }
  template <typename U>
  bool operator==(const DefaultInitAllocator<U>&) const noexcept {
    return true;
  }
};
}  // namespace detail

//! Per-cell feature vectors on one geometry, stored cell-major and contiguous:
//! values()[cell * count() + feature], cell = geometry().index(x, y).
class FeatureStack {
 public:
  FeatureStack() = default;
  //! All features 0 (the bias too: fill it in, or build with buildFeatureStack).
  FeatureStack(core::GridGeometry geometry, std::vector<FeatureInfo> features);

  const core::GridGeometry& geometry() const { return geometry_; }
  std::size_t count() const { return features_.size(); }  //!< features per cell
  std::size_t cellCount() const { return geometry_.cellCount(); }
  //! What each component of a feature vector is, in order.
  const std::vector<FeatureInfo>& info() const { return features_; }
  std::vector<std::string> names() const;
  std::optional<std::size_t> indexOf(const std::string& name) const;

  //! The feature vector of a cell: count() floats.
  const float* features(std::size_t cellIndex) const { return values_.data() + cellIndex * count(); }
  float* features(std::size_t cellIndex) { return values_.data() + cellIndex * count(); }
  const float* features(int x, int y) const { return features(geometry_.index(x, y)); }
  float value(std::size_t feature, int x, int y) const { return features(x, y)[feature]; }
  //! All values, cell-major (cellCount() * count() floats).
  std::span<const float> values() const { return values_; }
  std::span<float> values() { return values_; }

  //! One feature as a grid (a copy).
  core::Grid<float> featureGrid(std::size_t feature) const;
  //! nullopt when there is no such feature.
  std::optional<core::Grid<float>> featureGrid(const std::string& name) const;

  //! One layer per feature, in order: types "binary", "feature" (blurred) and "bias", units "1";
  //! metadata: feature_set, feature_count, feature_blur and, per blurred feature,
  //! "feature.<name>.source" and "feature.<name>.radius_cells". Write it with writeLayerStack.
  core::Expected<io::LayerStack> toLayerStack() const;
  //! The inverse: the stack's binary/feature/bias layers in order (other layers are ignored).
  static core::Expected<FeatureStack> fromLayerStack(const io::LayerStack& stack);

  //! The feature set's name (recorded in the layer stack's metadata).
  std::string setName;

 private:
  friend core::Expected<FeatureStack> buildFeatureStack(const FeatureSet&, const BinaryMaps&, const BuildOptions&);
  friend core::Status rebuildFeatureStack(FeatureStack&, const FeatureSet&, const BinaryMaps&, const BuildOptions&);
  struct Uninitialised {};
  FeatureStack(core::GridGeometry geometry, std::vector<FeatureInfo> features, Uninitialised);

  core::GridGeometry geometry_{};
  std::vector<FeatureInfo> features_;
  std::vector<float, detail::DefaultInitAllocator<float>> values_;
};

//! Builds the stack of `set` from binary maps on one geometry (maps the set does not use are
//! ignored). Row by row: the vertical pass of all radii of a map at once, then the horizontal
//! pass per radius, then a transpose into the cell-major result (AVX2 where the CPU has it). The
//! number of threads never changes a value. Errors: a missing map (unless missingMapsEmpty),
//! maps on different geometries, a radius out of range for the grid's resolution.
core::Expected<FeatureStack> buildFeatureStack(const FeatureSet& set, const BinaryMaps& maps,
                                               const BuildOptions& options = {});
//! The same into an existing stack (e.g. rebuilt when new scans or intel arrive): its storage is
//! reused when the geometry and the feature count are unchanged, so nothing but a little scratch
//! is allocated and no fresh pages need zeroing. On error `stack` is left as it was.
core::Status rebuildFeatureStack(FeatureStack& stack, const FeatureSet& set, const BinaryMaps& maps,
                                 const BuildOptions& options = {});

//! A binary map from a float layer: value >= threshold is present; NaN is absent.
core::Grid<std::uint8_t> binaryFromLayer(const core::Grid<float>& layer, float threshold = 0.5f);

//! BGR colour [0, 255] of a binary map in pictures: obstacle black, road gold, grass green,
//! avoidance red, a few other known names fixed, any other name a distinct palette colour.
struct Bgr {
  std::uint8_t b = 0, g = 0, r = 0;
  bool operator==(const Bgr&) const = default;
};
Bgr featureColour(const std::string& source, std::size_t otherIndex = 0);

//! Colour-coded picture of binary maps, `scale` pixels per cell, row 0 = top of the map, white
//! where no map is set. Overlaps: terrain first, then avoidance, then obstacle on top.
//! Written atomically (PNG by the path's extension, through OpenCV).
core::Status writeFeatureMapPng(const BinaryMaps& maps, const std::string& path, int scale = 1);
//! The same from a stack's binary features.
core::Status writeFeatureMapPng(const FeatureStack& stack, const std::string& path, int scale = 1);

}  // namespace latnav::perception
