#pragma once
//! IocRewardLayer: the learned reward as a cost layer. Beside the log-odds obstacle layer in the
//! layered cost map, it turns the paper's IOC planner into a profile of the same stack: the
//! lattice planner then searches the learned costs directly and its plans are kinematically
//! feasible by construction.
//!
//! Cost per metre of a master cell = scale * (c_min + exp(theta^T phi)) / r_f, phi the feature
//! vector of the feature-stack cell containing the master cell's centre and r_f the feature grid's
//! resolution: the learner's cost per cell length expressed per metre, so a plan's cost in nats
//! matches the learned model's. Master cells outside the feature stack are unknown (NaN). Default
//! combination: sum (on top of the obstacle layer; lethal still wins).
//!
//! Weights can be swapped at any time, from any thread (setWeights: an atomic pointer swap); the
//! next update recomputes the whole layer with them, while planners keep searching the snapshot
//! they hold.
//!
//! Registry type "ioc_reward" (registerLearnLayers):
//!   - {name: reward, type: ioc_reward, behaviour: ../behaviours/edge_of_road.yaml,
//!      site: ../sites/a, scale: 1.0}
#include <atomic>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "latnav/costlayers/CostLayer.hpp"
#include "latnav/learn/Behaviour.hpp"
#include "latnav/learn/HeadingFeatures.hpp"
#include "latnav/perception/FeatureStack.hpp"
#include "latnav/primitives/MotionPrimitiveSet.hpp"

namespace latnav::costlayers {
class LayerRegistry;
}

namespace latnav::learn {

class IocRewardLayer : public costlayers::CostLayer {
 public:
  explicit IocRewardLayer(std::string name, costlayers::CombineRule rule = costlayers::CombineRule::Sum,
                          double scale = 1.0);

  std::string type() const override { return "ioc_reward"; }
  core::Status configure(const core::GridGeometry& geometry) override;
  void update(const core::CostGrid& master, const costlayers::CellWindow& window) override;
  costlayers::CellWindow dirtyWindow() const override;

  //! The feature stack (any geometry; sampled at master cell centres). Marks everything dirty.
  core::Status setFeatures(std::shared_ptr<const perception::FeatureStack> features);
  //! Cells where the mask is 0 cost `unobservedCost_per_m` (e.g. the profile's unknown cost)
  //! instead of what an all-zero feature vector costs: the robot has no evidence of their terrain.
  //! (Not NaN: in a sum the layers below would then decide, and a free LiDAR cell costs nothing.)
  //! On the feature stack's geometry; shared with its owner (perception::LiveFeatures::observed()),
  //! read at updates. nullptr: every cell known.
  void setObservedMask(std::shared_ptr<const core::Grid<std::uint8_t>> mask, float unobservedCost_per_m);
  //! Cells where the mask is 1 are lethal (+inf): the robot's solid cells (LiDAR occupancy and
  //! solid camera classes, perception::LiveFeatures::solid()), as they were in training, where the
  //! learner never entered them. On the feature stack's geometry; nullptr: none.
  void setLethalMask(std::shared_ptr<const core::Grid<std::uint8_t>> mask);
  //! The stack's values changed in place inside `featureWindow` (feature-stack cells, e.g.
  //! perception::LiveFeatures::update()): only the master cells there are recomputed. Call from
  //! the thread that updates the map.
  void markFeaturesChanged(const costlayers::CellWindow& featureWindow);
  //! New weights, one per feature of the stack; thread-safe. Errors: wrong count, not finite.
  core::Status setWeights(std::vector<double> weights);
  core::Status setBehaviour(const Behaviour& behaviour);
  std::shared_ptr<const std::vector<double>> weights() const { return weights_.load(); }
  //! A lattice behaviour's (train --model lattice) learned cost of each primitive [nats, times the
  //! layer's scale]: its terms times the primitive's length in feature-grid cells, turning,
  //! turning in place and reversing, plus the in-place floor (learn/LatticeMaxEnt.hpp). The
  //! planner adds them to the actions (LatticeEnvironment::setLearnedActionCosts). Empty for a
  //! grid behaviour or before one is set.
  std::vector<double> primitiveCosts(const primitives::MotionPrimitiveSet& primitives) const;
  //! A lattice behaviour's heading features as direction-dependent extra costs on the layer's
  //! grid for the planner (LatticeEnvironment::setHeadingCosts): [bin * cells + cell] per metre,
  //! scale * sum_f term_f psi_f(cell, b) / r_f (the learned terms are > 0, so the extras are >= 0
  //! and the planner's heuristics stay admissible). With the layer's own cost a cell crossed in
  //! bin b costs the lattice model's c_min + exp(theta^T phi) + sum_f term_f psi_f per cell length.
  //! nullptr without heading features; 0 on cells the layer makes NaN, lethal or unobserved.
  //! The features themselves (a distance transform of the stack) are computed once and reused
  //! until the stack changes (setFeatures, markFeaturesChanged) or other headings or heading
  //! features are asked for (headingFeatureComputations() counts them).
  std::shared_ptr<const std::vector<float>> headingCosts(const primitives::HeadingSet& headings) const;
  std::uint64_t headingFeatureComputations() const;
  std::shared_ptr<const perception::FeatureStack> features() const { return features_; }
  double scale() const { return scale_; }

 private:
  void rebuildIndex();
  double scale_;
  std::shared_ptr<const perception::FeatureStack> features_;
  std::atomic<std::shared_ptr<const std::vector<double>>> weights_;
  struct PrimitiveTerms {
    std::vector<double> values;
    double minTurnInPlaceCost = 0.0;
    std::vector<HeadingFeatureSpec> headingFeatures;
    std::vector<double> headingTerms;
    double minStepCost = 3.0;  //!< the lattice behaviour's floor c_min (none set: kMinStepCost)
  };

  std::atomic<std::shared_ptr<const PrimitiveTerms>> terms_;
  std::atomic<std::size_t> featureCount_{0};  //!< the stack's, for setWeights from other threads
  std::atomic<bool> dirty_{true};             //!< everything (weights or the stack replaced)
  costlayers::CellWindow partialDirty_{};      //!< master cells whose features changed in place
  std::shared_ptr<const core::Grid<std::uint8_t>> observed_, lethal_;
  float unobservedCost_ = 0.0f;
  std::vector<std::int64_t> featureCell_;  //!< per master cell: its feature-stack cell, -1 outside
  std::uint64_t featureVersion_ = 0;       //!< +1 whenever the stack or its values change
  struct HeadingCache {
    std::uint64_t featureVersion = 0;
    std::vector<double> headingAngles;
    std::vector<HeadingFeatureSpec> specs;
    std::shared_ptr<const HeadingFeatures> features;  //!< nullptr: not computed (or failed)
    std::uint64_t computations = 0;
  };
  mutable std::mutex headingMutex_;
  mutable HeadingCache headingCache_;
};

//! Adds "ioc_reward" to a registry (the profiles' loader calls it).
void registerLearnLayers(costlayers::LayerRegistry& registry);

}  // namespace latnav::learn
