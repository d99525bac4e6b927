#pragma once
//! Behaviour: what training produces and the reward layer reads: a feature set (which maps, which
//! blur radii, a bias), one weight per feature, and how the weights were trained. Written as YAML,
//! atomically (write, fsync, rename), so a crash never leaves a half-written behaviour.
//!
//!   # latnav behaviour: cost per cell length = 3 + exp(theta^T phi) ...
//!   format_version: 1
//!   latnav_version: 0.1.0
//!   name: edge_of_road
//!   model: {cost_per_cell: 3 + exp(theta^T phi), min_step_cost: 3}   # kind: grid (the default)
//!   # a lattice behaviour (train --model lattice) adds (its floor may differ from 3):
//!   #   model: {kind: lattice, ..., min_turn_in_place_cost: 4}
//!   #   primitive_terms: {length: 1.3, turn: 3.5, turn_in_place: 7.9, reverse: 1}
//!   feature_set: {name: edge_of_road, bias: true, maps: [{source: road, radii: [3, 6]}, ...]}
//!   weights: {road: -1.25, road_blur3: 0.4, ..., bias: 0.1}     # every feature of the set, once
//!   training: {demonstrations: [d1.csv, ...], iterations: 17, evaluations: 19, status: converged,
//!              log_likelihood: -1467.85, initial_log_likelihood: -5123.0, seconds: 3.2,
//!              init: random, seed: 7, held_out_log_likelihood: -312.5}
//!
//! Loading is strict: unknown keys, missing or extra weights, weights that are not finite and a
//! format version this latnav cannot read are errors naming the file, the line and the key.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "latnav/core/Expected.hpp"
#include "latnav/learn/HeadingFeatures.hpp"
#include "latnav/perception/FeatureStack.hpp"

namespace latnav::learn {

struct TrainingRecord {
  std::vector<std::string> demonstrations;
  int iterations = 0;
  int evaluations = 0;
  std::string status;
  double logLikelihood = 0.0;
  double initialLogLikelihood = 0.0;
  std::optional<double> heldOutLogLikelihood;
  double seconds = 0.0;
  std::string init;  //!< "random", "zeros" or the warm-start file
  std::uint64_t seed = 0;
};

struct Behaviour {
  std::string name;
  perception::FeatureSet featureSet;
  std::vector<double> weights;  //!< in featureSet.featureNames() order
  //! The learner that made it: "grid" (MaxEntIoc.hpp, the paper's) or "lattice" (LatticeMaxEnt.hpp).
  std::string model = "grid";
  //! lattice: the learned per-primitive terms exp(eta_j) in primitiveTermName order (length, turn,
  //! turn_in_place, reverse), in primitiveTermUnit's units (nats per cell length of the feature
  //! grid, nats per rad), and the in-place turning floor [nats/rad]. Empty / 0 for grid.
  std::vector<double> primitiveTerms;
  double minTurnInPlaceCost = 0.0;
  //! The cost floor c_min per cell length [nats] in c = c_min + exp(theta^T phi): always
  //! kMinStepCost for grid (the grid learner's); a lattice behaviour's model may lower it
  //! (LatticeModelOptions::minStepCost; YAML `model: {min_step_cost: 1.5, ...}`).
  double minStepCost = 3.0;
  //! lattice: heading-dependent features (HeadingFeatures.hpp) and their learned terms exp(eta_H)
  //! [nats per cell length of the feature grid where the feature is 1], > 0 (YAML
  //! `heading_features: {wrong_side:road: 1.9}`).
  std::vector<HeadingFeatureSpec> headingFeatures;
  std::vector<double> headingTerms;
  std::optional<TrainingRecord> training;
  std::string file;  //!< where it was loaded from, for messages

  std::vector<std::string> featureNames() const { return featureSet.featureNames(); }

  static core::Expected<Behaviour> load(const std::string& path);
  static core::Expected<Behaviour> parse(const std::string& yamlText, const std::string& file);
  std::string toYaml() const;
  //! Atomic write (see the file comment).
  core::Status save(const std::string& path) const;
  //! Errors: a weight count that differs from the set's features, a weight that is not finite; a
  //! lattice behaviour without its kPrimitiveTerms positive finite terms and floor.
  core::Status validate() const;
};

}  // namespace latnav::learn
