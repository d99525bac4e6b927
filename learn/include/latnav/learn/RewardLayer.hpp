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
#include <memory>
#include <string>
#include <vector>

#include "latnav/costlayers/CostLayer.hpp"
#include "latnav/costlayers/FeatureStack.hpp"
#include "latnav/learn/Behaviour.hpp"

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
  core::Status setFeatures(std::shared_ptr<const costlayers::FeatureStack> features);
  //! New weights, one per feature of the stack; thread-safe. Errors: wrong count, not finite.
  core::Status setWeights(std::vector<double> weights);
  core::Status setBehaviour(const Behaviour& behaviour);
  std::shared_ptr<const std::vector<double>> weights() const { return weights_.load(); }
  std::shared_ptr<const costlayers::FeatureStack> features() const { return features_; }
  double scale() const { return scale_; }

 private:
  void rebuildIndex();
  double scale_;
  std::shared_ptr<const costlayers::FeatureStack> features_;
  std::atomic<std::shared_ptr<const std::vector<double>>> weights_;
  std::atomic<bool> dirty_{true};
  std::vector<std::int64_t> featureCell_;  //!< per master cell: its feature-stack cell, -1 outside
};

//! Adds "ioc_reward" to a registry (the profiles' loader calls it).
void registerLearnLayers(costlayers::LayerRegistry& registry);

}  // namespace latnav::learn
