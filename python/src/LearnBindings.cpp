// Bindings of latnav::learn: demonstrations from numpy trajectories or cells, MaxEnt IOC training
// (weights and log-likelihoods as numpy), one demonstration's evaluation (log-likelihood,
// gradient, expected visits), the learned per-cell costs, site feature folders, and behaviour
// files (load, save, build from a training result).
#include "latnav/learn/Behaviour.hpp"
#include "latnav/learn/Demonstration.hpp"
#include "latnav/learn/MaxEntIoc.hpp"
#include "latnav/learn/SiteFeatures.hpp"

#include "Bindings.hpp"
#include "Convert.hpp"

namespace latnav::python {

namespace {

using perception::FeatureStack;

//! The lethal mask of a demonstration: none (empty grid) or an array on the stack's geometry.
core::Grid<std::uint8_t> lethalMask(const std::optional<ByteArray>& lethal, const FeatureStack& stack) {
  if (!lethal) return {};
  const auto& g = stack.geometry();
  return arrayToGrid(*lethal, "lethal", g.resolution_m, g.origin);
}

std::shared_ptr<const FeatureStack> needStack(const std::shared_ptr<FeatureStack>& stack) {
  if (!stack) throw py::value_error("stack: expected a FeatureStack, got None");
  return stack;
}

//! What a demonstration's evaluation gives Python.
struct Evaluation {
  learn::DemoEvaluation result;
  std::vector<double> gradient;
  core::Grid<float> visits;
};

}  // namespace

void bindLearn(py::module_& m) {
  m.attr("MIN_STEP_COST") = learn::kMinStepCost;

  py::class_<learn::Demonstration>(m, "Demonstration",
                                   "A demonstration ready for the learner (learn/Demonstration.hpp): an 8-connected "
                                   "cell path on its own feature stack.")
      .def_readonly("name", &learn::Demonstration::name)
      .def_property_readonly(
          "stack", [](const learn::Demonstration& d) { return std::const_pointer_cast<FeatureStack>(d.stack); },
          "Its feature stack (the same object the demonstration was made with).")
      .def_property_readonly(
          "cells", [](py::object self) { return cellsView(self.cast<const learn::Demonstration&>().cells, self); },
          "(N, 2) int32 cells [x, y], start .. goal.")
      .def_property_readonly(
          "passable", [](py::object self) { return gridView(self.cast<const learn::Demonstration&>().passable, self); },
          "(height, width) uint8: 1 where the learner's model may go.")
      .def_property_readonly("start",
                             [](const learn::Demonstration& d) { return py::make_tuple(d.start().x, d.start().y); })
      .def_property_readonly("goal",
                             [](const learn::Demonstration& d) { return py::make_tuple(d.goal().x, d.goal().y); })
      .def_property_readonly("length_cells", &learn::Demonstration::lengthCells)
      .def_readonly("lethal_cells_on_path", &learn::Demonstration::lethalCellsOnPath)
      .def_readonly("warnings", &learn::Demonstration::warnings)
      .def("__repr__", [](const learn::Demonstration& d) {
        return "Demonstration('" + d.name + "', " + std::to_string(d.cells.size()) + " cells)";
      });

  m.def(
      "make_demonstration",
      [](std::string name, const DoubleArray& trajectory, const std::shared_ptr<FeatureStack>& stack,
         const std::optional<ByteArray>& lethal, double maxLethalFraction, const std::optional<DoubleArray>& times) {
        auto s = needStack(stack);
        const core::Trajectory t = arrayToTrajectory(trajectory, times, "make_demonstration: trajectory");
        return unwrap(learn::makeDemonstration(std::move(name), t, s, lethalMask(lethal, *s), {maxLethalFraction}));
      },
      py::arg("name"), py::arg("trajectory"), py::arg("stack"), py::arg("lethal") = py::none(),
      py::arg("max_lethal_fraction") = 0.05, py::arg("times") = py::none(),
      "Rasterises a driven trajectory ((N, 2) [x, y] or (N, 3) [x, y, theta], metres) on the stack's grid and "
      "validates it (learn/Demonstration.hpp). lethal: optional (height, width) mask on the stack's geometry, nonzero "
      "= lethal. Rejections raise latnav.Error naming the demonstration, the pose and the cell.");
  m.def(
      "make_demonstration_from_cells",
      [](std::string name, const IntArray& cells, const std::shared_ptr<FeatureStack>& stack,
         const std::optional<ByteArray>& lethal, double maxLethalFraction) {
        auto s = needStack(stack);
        return unwrap(learn::makeDemonstrationFromCells(std::move(name),
                                                        arrayToCells(cells, "make_demonstration_from_cells: cells"), s,
                                                        lethalMask(lethal, *s), {maxLethalFraction}));
      },
      py::arg("name"), py::arg("cells"), py::arg("stack"), py::arg("lethal") = py::none(),
      py::arg("max_lethal_fraction") = 0.05,
      "The same from cells [x, y] on the stack's grid (first the start, last the goal).");

  py::enum_<learn::TrainStatus> trainStatus(m, "TrainStatus");
  trainStatus.value("CONVERGED", learn::TrainStatus::Converged)
      .value("MAX_ITERATIONS", learn::TrainStatus::MaxIterations)
      .value("DEADLINE", learn::TrainStatus::Deadline)
      .value("CANCELLED", learn::TrainStatus::Cancelled)
      .value("LINE_SEARCH_FAILED", learn::TrainStatus::LineSearchFailed)
      .value("SOLVER_FAILED", learn::TrainStatus::SolverFailed);
  setEnumStr(trainStatus, [](auto v) { return learn::toString(v); });

  py::class_<learn::TrainIteration>(m, "TrainIteration")
      .def_readonly("iteration", &learn::TrainIteration::iteration)
      .def_readonly("log_likelihood", &learn::TrainIteration::logLikelihood)
      .def_readonly("gradient_norm", &learn::TrainIteration::gradientNorm)
      .def_readonly("step", &learn::TrainIteration::step)
      .def_readonly("evaluations", &learn::TrainIteration::evaluations)
      .def_readonly("seconds", &learn::TrainIteration::seconds);

  py::class_<learn::TrainResult>(m, "TrainResult", "What train_max_ent returns (learn/MaxEntIoc.hpp).")
      .def_property_readonly(
          "theta", [](py::object self) { return doublesView(self.cast<const learn::TrainResult&>().theta, self); },
          "The best weights found, in the stack's feature order (read-only float64 view).")
      .def_readonly("log_likelihood", &learn::TrainResult::logLikelihood, "Of theta, total over the demonstrations.")
      .def_readonly("initial_log_likelihood", &learn::TrainResult::initialLogLikelihood)
      .def_readonly("status", &learn::TrainResult::status)
      .def_readonly("evaluations", &learn::TrainResult::evaluations)
      .def_readonly("message", &learn::TrainResult::message, "What stopped it, in words.")
      .def_readonly("history", &learn::TrainResult::history, "Per accepted iteration; 0 is the initial weights.")
      .def_property_readonly(
          "iterations",
          [](const learn::TrainResult& r) { return r.history.empty() ? 0 : static_cast<int>(r.history.size()) - 1; })
      .def("__repr__", [](const learn::TrainResult& r) {
        return std::string("TrainResult(status=") + learn::toString(r.status) +
               ", log_likelihood=" + py::repr(py::float_(r.logLikelihood)).cast<std::string>() + ")";
      });

  m.def(
      "random_weights",
      [](std::size_t count, std::uint64_t seed, double range) {
        return doublesToArray(learn::randomWeights(count, seed, range));
      },
      py::arg("count"), py::arg("seed"), py::arg("range") = 5.0,
      "Weights uniform in [-range, range] from a seed (the paper's start).");

  m.def(
      "train_max_ent",
      [](const std::vector<const learn::Demonstration*>& demos, std::optional<DoubleArray> theta0, std::uint64_t seed,
         int maxIterations, double tolerance, double gradientTolerance, double l2, int threads, bool whiten,
         std::optional<double> timeLimit_s) {
        if (demos.empty()) throw py::value_error("train_max_ent: expected at least one demonstration");
        std::vector<learn::Demonstration> copies;
        copies.reserve(demos.size());
        for (const auto* d : demos) {
          if (d == nullptr) throw py::value_error("train_max_ent: a demonstration is None");
          copies.push_back(*d);
        }
        std::vector<double> theta;
        if (theta0) {
          if (theta0->ndim() != 1)
            throw py::value_error("train_max_ent: theta0: expected a 1D array, got shape " + shapeText(*theta0));
          theta.assign(theta0->data(), theta0->data() + theta0->shape(0));
        } else {
          theta = learn::randomWeights(copies.front().stack->count(), seed);
        }
        learn::TrainOptions options;
        options.maxIterations = maxIterations;
        options.tolerance = tolerance;
        options.gradientTolerance = gradientTolerance;
        options.l2 = l2;
        options.threads = threads;
        options.whiten = whiten;
        const core::StopCondition stop =
            timeLimit_s ? core::StopCondition::afterSeconds(*timeLimit_s) : core::StopCondition::never();
        core::Expected<learn::TrainResult> result = core::makeError("");
        {
          py::gil_scoped_release release;
          result = learn::trainMaxEnt(copies, theta, options, stop);
        }
        return unwrap(std::move(result));
      },
      py::arg("demonstrations"), py::arg("theta0") = py::none(), py::arg("seed") = 1, py::arg("max_iterations") = 200,
      py::arg("tolerance") = 1e-7, py::arg("gradient_tolerance") = 1e-6, py::arg("l2") = 0.0, py::arg("threads") = 1,
      py::arg("whiten") = true, py::arg("time_limit_s") = py::none(),
      "MaxEnt IOC by L-BFGS on the total log-likelihood of the demonstrations (learn/MaxEntIoc.hpp): cost per cell "
      "length 3 + exp(theta . phi). theta0: the start (default: uniform in [-5, 5] from `seed`). Returns a "
      "TrainResult (theta, status, log_likelihood, history). Errors (latnav.Error): demonstrations on stacks with "
      "different features, a theta0 of the wrong size.");

  py::class_<Evaluation>(m, "DemoEvaluation", "One demonstration's log-likelihood under theta and its gradient.")
      .def_property_readonly("log_likelihood", [](const Evaluation& e) { return e.result.logLikelihood; })
      .def_property_readonly("path_cost", [](const Evaluation& e) { return e.result.pathCost; })
      .def_property_readonly("soft_value", [](const Evaluation& e) { return e.result.softValue; })
      .def_property_readonly("absorbed", [](const Evaluation& e) { return e.result.absorbed; })
      .def_property_readonly("converged",
                             [](const Evaluation& e) { return e.result.status == learn::SolveStatus::Converged; })
      .def_property_readonly("status",
                             [](const Evaluation& e) { return std::string(learn::toString(e.result.status)); })
      .def_property_readonly("gradient",
                             [](py::object self) { return doublesView(self.cast<const Evaluation&>().gradient, self); })
      .def_property_readonly(
          "visits", [](py::object self) { return gridView(self.cast<const Evaluation&>().visits, self); },
          "Expected visits per cell (height, width).");
  m.def(
      "evaluate_demonstration",
      [](const DoubleArray& theta, const learn::Demonstration& demo, bool wholeMap) {
        if (theta.ndim() != 1)
          throw py::value_error("evaluate_demonstration: theta: expected a 1D array, got shape " + shapeText(theta));
        const std::vector<double> t(theta.data(), theta.data() + theta.shape(0));
        if (t.size() != demo.stack->count())
          throw py::value_error("evaluate_demonstration: theta has " + std::to_string(t.size()) +
                                " weights, the stack " + std::to_string(demo.stack->count()) + " features");
        Evaluation e;
        e.gradient.assign(t.size(), 0.0);
        {
          py::gil_scoped_release release;
          learn::IocWorkspace ws;
          learn::SolverOptions options;
          options.wholeMap = wholeMap;
          e.result = learn::evaluateDemonstration(t, demo, ws, options, &e.gradient);
          e.visits = learn::visitationGrid(ws, demo.stack->geometry());
        }
        return e;
      },
      py::arg("theta"), py::arg("demonstration"), py::arg("whole_map") = false,
      "Log-likelihood W(start) - cost(path) of one demonstration, its gradient in theta, and the expected visits.");

  m.def(
      "cell_costs",
      [](const DoubleArray& theta, const std::shared_ptr<FeatureStack>& stack) {
        if (theta.ndim() != 1)
          throw py::value_error("cell_costs: theta: expected a 1D array, got shape " + shapeText(theta));
        return gridToArray(unwrap(
            learn::cellCosts(std::vector<double>(theta.data(), theta.data() + theta.shape(0)), *needStack(stack))));
      },
      py::arg("theta"), py::arg("stack"),
      "The learned cost per cell length, 3 + exp(theta . phi), (height, width) float32.");
  m.def(
      "most_likely_path",
      [](const FloatArray& cellCost, const ByteArray& passable, std::array<int, 2> start, std::array<int, 2> goal) {
        const auto costs = arrayToGrid(cellCost, "most_likely_path: cell_cost", 1.0, {});
        const auto pass = arrayToGrid(passable, "most_likely_path: passable", 1.0, {});
        if (!(costs.geometry() == pass.geometry()))
          throw py::value_error("most_likely_path: cell_cost " + shapeText(cellCost) + " and passable " +
                                shapeText(passable) + " differ in shape");
        double cost = 0.0;
        auto cells = learn::mostLikelyPath(costs, pass, {start[0], start[1]}, {goal[0], goal[1]}, &cost);
        py::array_t<int> out({static_cast<py::ssize_t>(cells.size()), py::ssize_t{2}});
        auto r = out.mutable_unchecked<2>();
        for (std::size_t i = 0; i < cells.size(); ++i) {
          r(static_cast<py::ssize_t>(i), 0) = cells[i].x;
          r(static_cast<py::ssize_t>(i), 1) = cells[i].y;
        }
        return py::make_tuple(out, cells.empty() ? py::object(py::none()) : py::object(py::float_(cost)));
      },
      py::arg("cell_cost"), py::arg("passable"), py::arg("start"), py::arg("goal"),
      "The model's most likely path (Dijkstra on the cell costs over passable cells, 8-connected): ((N, 2) cells, "
      "cost), ((0, 2), None) when the goal cannot be reached.");

  py::class_<learn::SiteFeatures>(m, "SiteFeatures",
                                  "A site's feature stack and lethal cells (learn/SiteFeatures.hpp).")
      .def_property_readonly(
          "stack", [](const learn::SiteFeatures& s) { return std::const_pointer_cast<FeatureStack>(s.stack); })
      .def_property_readonly(
          "lethal", [](py::object self) { return gridView(self.cast<const learn::SiteFeatures&>().lethal, self); })
      .def_property_readonly("maps",
                             [](py::object self) {
                               py::dict out;
                               for (const auto& [name, grid] : self.cast<const learn::SiteFeatures&>().maps)
                                 out[py::str(name)] = gridView(grid, self);
                               return out;
                             })
      .def_readonly("folder", &learn::SiteFeatures::folder);
  m.def(
      "load_site_features",
      [](const perception::FeatureSet& set, const std::string& folder, const std::string& lethalMap,
         bool missingMapsEmpty) {
        learn::SiteOptions options;
        options.lethalMap = lethalMap;
        options.missingMapsEmpty = missingMapsEmpty;
        return unwrap(learn::loadSiteFeatures(set, folder, options));
      },
      py::arg("feature_set"), py::arg("folder"), py::arg("lethal_map") = "obstacle",
      py::arg("missing_maps_empty") = false,
      "A feature set's stack from a layer-stack folder (latnav features build / map build).");

  py::class_<learn::TrainingRecord>(m, "TrainingRecord",
                                    "How a behaviour's weights were trained (its `training:` record).")
      .def(py::init<>())
      .def_static(
          "from_result",
          [](const learn::TrainResult& r, std::vector<std::string> demonstrations, double seconds, std::string init,
             std::uint64_t seed) {
            learn::TrainingRecord t;
            t.demonstrations = std::move(demonstrations);
            t.iterations = r.history.empty() ? 0 : static_cast<int>(r.history.size()) - 1;
            t.evaluations = r.evaluations;
            t.status = learn::toString(r.status);
            t.logLikelihood = r.logLikelihood;
            t.initialLogLikelihood = r.initialLogLikelihood;
            t.seconds = seconds;
            t.init = std::move(init);
            t.seed = seed;
            return t;
          },
          py::arg("result"), py::arg("demonstrations") = std::vector<std::string>{}, py::arg("seconds") = 0.0,
          py::arg("init") = "random", py::arg("seed") = 0)
      .def_readwrite("demonstrations", &learn::TrainingRecord::demonstrations)
      .def_readwrite("iterations", &learn::TrainingRecord::iterations)
      .def_readwrite("evaluations", &learn::TrainingRecord::evaluations)
      .def_readwrite("status", &learn::TrainingRecord::status)
      .def_readwrite("log_likelihood", &learn::TrainingRecord::logLikelihood)
      .def_readwrite("initial_log_likelihood", &learn::TrainingRecord::initialLogLikelihood)
      .def_readwrite("held_out_log_likelihood", &learn::TrainingRecord::heldOutLogLikelihood)
      .def_readwrite("seconds", &learn::TrainingRecord::seconds)
      .def_readwrite("init", &learn::TrainingRecord::init)
      .def_readwrite("seed", &learn::TrainingRecord::seed);

  py::class_<learn::Behaviour, std::shared_ptr<learn::Behaviour>>(
      m, "Behaviour", "A feature set, one weight per feature and its training record (learn/Behaviour.hpp).")
      .def(py::init([](std::string name, perception::FeatureSet set, const DoubleArray& weights,
                       std::optional<learn::TrainingRecord> training) {
             if (weights.ndim() != 1)
               throw py::value_error("Behaviour: weights: expected a 1D array, got shape " + shapeText(weights));
             auto b = std::make_shared<learn::Behaviour>();
             b->name = std::move(name);
             b->featureSet = std::move(set);
             b->weights.assign(weights.data(), weights.data() + weights.shape(0));
             b->training = std::move(training);
             check(b->validate());
             return b;
           }),
           py::arg("name"), py::arg("feature_set"), py::arg("weights"), py::arg("training") = py::none(),
           "Errors (latnav.Error): a weight count that differs from the set's features, a weight not finite.")
      .def_static(
          "load",
          [](const std::string& path) {
            return std::make_shared<learn::Behaviour>(unwrap(learn::Behaviour::load(path)));
          },
          py::arg("path"), "Reads a behaviour YAML (latnav train --out); strict, errors name the file, line and key.")
      .def_static(
          "parse",
          [](const std::string& text, const std::string& file) {
            return std::make_shared<learn::Behaviour>(unwrap(learn::Behaviour::parse(text, file)));
          },
          py::arg("text"), py::arg("file") = "<python>")
      .def_readwrite("name", &learn::Behaviour::name)
      .def_readwrite("feature_set", &learn::Behaviour::featureSet)
      .def_property(
          "weights", [](const learn::Behaviour& b) { return doublesToArray(b.weights); },
          [](learn::Behaviour& b, const DoubleArray& w) {
            if (w.ndim() != 1)
              throw py::value_error("Behaviour.weights: expected a 1D array, got shape " + shapeText(w));
            b.weights.assign(w.data(), w.data() + w.shape(0));
          },
          "The weights in feature_names() order (a copy; assign a new array to change them).")
      .def_readwrite("training", &learn::Behaviour::training)
      .def_readonly("file", &learn::Behaviour::file)
      .def("feature_names", &learn::Behaviour::featureNames)
      .def("to_yaml", &learn::Behaviour::toYaml)
      .def(
          "save", [](const learn::Behaviour& b, const std::string& path) { check(b.save(path)); }, py::arg("path"),
          "Writes the YAML atomically (temporary file, fsync, rename).")
      .def("validate", [](const learn::Behaviour& b) { check(b.validate()); })
      .def("__repr__", [](const learn::Behaviour& b) {
        return "Behaviour('" + b.name + "', " + std::to_string(b.weights.size()) + " weights)";
      });
}

}  // namespace latnav::python
