#pragma once
//! OnlineTrainer: bounded, warm-started retraining in a background thread that never blocks
//! planning (paper §6). Every new demonstration starts a run over all demonstrations so far,
//! warm from the deployed weights, within a time budget (default 30 s). A demonstration that
//! arrives while a run is in progress cancels it and restarts it warm from that run's best
//! weights. The deployed weights change only when a run ends (converged, iteration limit or out
//! of time), and are then handed to `deploy` (e.g. IocRewardLayer::setWeights, an atomic swap),
//! so a planner always sees one whole weight vector, old or new.
//!
//!   OnlineTrainer trainer(theta0, {}, [&](const std::vector<double>& w, const TrainResult& r) {
//!     (void)layer.setWeights(w);
//!   });
//!   trainer.addDemonstration(demo);   // returns at once; training runs in the background
//!   trainer.waitIdle();
#include <condition_variable>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

#include "latnav/learn/MaxEntIoc.hpp"

namespace latnav::learn {

struct OnlineOptions {
  double budgetSeconds = 30.0;  //!< per run
  TrainOptions train{};
};

class OnlineTrainer {
 public:
  using Deploy = std::function<void(const std::vector<double>& weights, const TrainResult& result)>;

  OnlineTrainer(std::vector<double> initialWeights, OnlineOptions options, Deploy deploy);
  ~OnlineTrainer();  //!< cancels a run in progress and joins the thread
  OnlineTrainer(const OnlineTrainer&) = delete;
  OnlineTrainer& operator=(const OnlineTrainer&) = delete;

  //! Adds a demonstration and (re)starts retraining; never blocks on a run.
  void addDemonstration(Demonstration demo);
  //! Blocks until no run is in progress or pending.
  void waitIdle();

  bool running() const;  //!< a run is in progress
  std::vector<double> deployedWeights() const;
  std::size_t demonstrationCount() const;
  int runsCompleted() const;     //!< runs that ended and deployed their weights
  int runsCancelled() const;     //!< runs cut short by a newer demonstration
  std::vector<TrainResult> completedRuns() const;

 private:
  void loop();

  OnlineOptions options_;
  Deploy deploy_;
  mutable std::mutex mutex_;
  std::condition_variable wake_, idle_;
  std::vector<Demonstration> demos_;
  std::vector<double> deployed_;
  std::vector<double> warm_;  //!< where the next run starts: deployed, or a cancelled run's best
  std::vector<TrainResult> completed_;
  bool pending_ = false, running_ = false, quit_ = false;
  int cancelledRuns_ = 0;
  std::atomic<bool> cancel_{false};
  std::thread thread_;
};

}  // namespace latnav::learn
