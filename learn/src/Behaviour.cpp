#include "latnav/learn/Behaviour.hpp"

#include <yaml-cpp/yaml.h>

#include <charconv>
#include <cmath>
#include <limits>
#include <iomanip>
#include <set>
#include <sstream>

#include "latnav/core/AtomicFile.hpp"
#include "latnav/core/Version.hpp"
#include "latnav/core/YamlParams.hpp"
#include "latnav/learn/LatticeMaxEnt.hpp"
#include "latnav/learn/MaxEntIoc.hpp"
#include "latnav/core/Format.hpp"

namespace latnav::learn {

namespace {

//! The shortest text that reads back to the same double.
void emitFeatureSet(YAML::Emitter& out, const perception::FeatureSet& set) {
  out << YAML::BeginMap;
  out << YAML::Key << "name" << YAML::Value << set.name;
  if (!set.description.empty()) out << YAML::Key << "description" << YAML::Value << set.description;
  out << YAML::Key << "bias" << YAML::Value << set.bias;
  out << YAML::Key << "maps" << YAML::Value << YAML::BeginSeq;
  for (const auto& m : set.maps) {
    out << YAML::Flow << YAML::BeginMap << YAML::Key << "source" << YAML::Value << m.source;
    out << YAML::Key << (m.radiiInMeters ? "radii_m" : "radii") << YAML::Value << YAML::Flow << YAML::BeginSeq;
    for (double r : m.radii) out << YAML::Value << core::formatExact(r);
    out << YAML::EndSeq;
    if (!m.includeMap) out << YAML::Key << "include_map" << YAML::Value << false;
    out << YAML::EndMap;
  }
  out << YAML::EndSeq << YAML::EndMap;
}

//! The model's cost per cell length, as written in behaviour files: "3 + exp(theta^T phi)".
std::string costForm(double minStepCost) { return core::formatExact(minStepCost) + " + exp(theta^T phi)"; }

}  // namespace

namespace {
// Features lie in [0, 1]; a weight beyond this makes exp(theta^T phi) overflow the cost maps.
constexpr double kMaxWeight = 1000.0;
// A primitive term is exp(eta) with eta clamped at kMaxExponent: at most exp(20) = 4.85e8.
const double kMaxTerm = std::exp(kMaxExponent);
}  // namespace

core::Status Behaviour::validate() const {
  const auto names = featureNames();
  if (weights.size() != names.size()) {
    std::ostringstream s;
    s << "behaviour " << name << ": " << weights.size() << " weights for the " << names.size()
      << " features of feature set " << featureSet.name;
    return core::makeError(s.str());
  }
  for (std::size_t i = 0; i < weights.size(); ++i)
    if (!std::isfinite(weights[i]) || std::abs(weights[i]) > kMaxWeight)
      return core::makeError("behaviour " + name + ": weight of " + names[i] +
                             ": expected a finite weight within +-1000, got " + std::to_string(weights[i]));
  if (headingTerms.size() != headingFeatures.size())
    return core::makeError("behaviour " + name + ": " + std::to_string(headingTerms.size()) + " terms for " +
                           std::to_string(headingFeatures.size()) + " heading features");
  for (std::size_t i = 0; i < headingTerms.size(); ++i)
    if (!(headingTerms[i] > 0.0) || !(headingTerms[i] <= kMaxTerm))
      return core::makeError("behaviour " + name + ": heading feature " + headingFeatures[i].name() +
                             ": expected a term in (0, 4.9e8] (nats per cell length), got " + core::formatExact(headingTerms[i]));
  if (model == "grid") {
    if (!primitiveTerms.empty()) return core::makeError("behaviour " + name + ": a grid behaviour has no primitive terms");
    if (minStepCost != kMinStepCost)
      return core::makeError("behaviour " + name + ": min_step_cost " + core::formatExact(minStepCost) + ": a grid behaviour's is " +
                             core::formatExact(kMinStepCost) + " (the grid learner's floor)");
    if (!headingFeatures.empty())
      return core::makeError("behaviour " + name + ": a grid behaviour has no heading features (they need the lattice model)");
    return core::Ok{};
  }
  if (model != "lattice")
    return core::makeError("behaviour " + name + ": model '" + model + "': expected grid or lattice");
  if (primitiveTerms.size() != kPrimitiveTerms)
    return core::makeError("behaviour " + name + ": a lattice behaviour needs " + std::to_string(kPrimitiveTerms) +
                           " primitive terms, got " + std::to_string(primitiveTerms.size()));
  for (std::size_t j = 0; j < kPrimitiveTerms; ++j)
    if (!(primitiveTerms[j] > 0.0) || !(primitiveTerms[j] <= kMaxTerm))
      return core::makeError("behaviour " + name + ": primitive term " + primitiveTermName(j) +
                             ": expected a number in (0, 4.9e8] (" + primitiveTermUnit(j) + "), got " +
                             core::formatExact(primitiveTerms[j]));
  if (!(minTurnInPlaceCost > 0.0) || !std::isfinite(minTurnInPlaceCost))
    return core::makeError("behaviour " + name + ": min_turn_in_place_cost: expected a finite number > 0, got " +
                           core::formatExact(minTurnInPlaceCost));
  if (!(minStepCost > 0.0) || !(minStepCost <= kMaxTerm))
    return core::makeError("behaviour " + name + ": min_step_cost: expected a number in (0, 4.9e8], got " + core::formatExact(minStepCost));
  return core::Ok{};
}

std::string Behaviour::toYaml() const {
  YAML::Emitter out;
  out << YAML::Comment("latnav behaviour: cost per cell length = " + costForm(minStepCost) +
                       " (theta: the weights, phi: the features)");
  out << YAML::BeginMap;
  out << YAML::Key << "format_version" << YAML::Value << kFormatVersion;
  out << YAML::Key << "latnav_version" << YAML::Value << kVersion;
  out << YAML::Key << "name" << YAML::Value << name;
  out << YAML::Key << "model" << YAML::Value << YAML::Flow << YAML::BeginMap;
  if (model != "grid") out << YAML::Key << "kind" << YAML::Value << model;
  out << YAML::Key << "cost_per_cell" << YAML::Value << costForm(minStepCost) << YAML::Key << "min_step_cost"
      << YAML::Value << core::formatExact(minStepCost);
  if (model == "lattice") out << YAML::Key << "min_turn_in_place_cost" << YAML::Value << core::formatExact(minTurnInPlaceCost);
  out << YAML::EndMap;
  if (model == "lattice") {
    out << YAML::Key << "primitive_terms" << YAML::Value << YAML::BeginMap;
    for (std::size_t j = 0; j < kPrimitiveTerms && j < primitiveTerms.size(); ++j)
      out << YAML::Key << primitiveTermName(j) << YAML::Value << core::formatExact(primitiveTerms[j])
          << YAML::Comment(primitiveTermUnit(j));
    out << YAML::EndMap;
    if (!headingFeatures.empty()) {
      out << YAML::Key << "heading_features" << YAML::Value << YAML::BeginMap;
      for (std::size_t i = 0; i < headingFeatures.size() && i < headingTerms.size(); ++i)
        out << YAML::Key << headingFeatures[i].name() << YAML::Value << core::formatExact(headingTerms[i])
            << YAML::Comment("nats per cell length");
      out << YAML::EndMap;
    }
  }
  out << YAML::Key << "feature_set" << YAML::Value;
  emitFeatureSet(out, featureSet);
  out << YAML::Key << "weights" << YAML::Value << YAML::BeginMap;
  const auto names = featureNames();
  for (std::size_t i = 0; i < names.size() && i < weights.size(); ++i)
    out << YAML::Key << names[i] << YAML::Value << core::formatExact(weights[i]);
  out << YAML::EndMap;
  if (training) {
    const auto& t = *training;
    out << YAML::Key << "training" << YAML::Value << YAML::BeginMap;
    out << YAML::Key << "demonstrations" << YAML::Value << YAML::BeginSeq;
    for (const auto& d : t.demonstrations) out << d;
    out << YAML::EndSeq;
    out << YAML::Key << "iterations" << YAML::Value << t.iterations;
    out << YAML::Key << "evaluations" << YAML::Value << t.evaluations;
    out << YAML::Key << "status" << YAML::Value << t.status;
    // A likelihood that was not evaluated (a budget ran out mid-solve) is written as null, read back as NaN.
    const auto likelihood = [&out](const char* key, double v) {
      out << YAML::Key << key << YAML::Value;
      if (std::isfinite(v))
        out << core::formatExact(v);
      else
        out << YAML::Null;
    };
    likelihood("log_likelihood", t.logLikelihood);
    likelihood("initial_log_likelihood", t.initialLogLikelihood);
    if (t.heldOutLogLikelihood) likelihood("held_out_log_likelihood", *t.heldOutLogLikelihood);
    out << YAML::Key << "seconds" << YAML::Value << core::formatExact(t.seconds);
    out << YAML::Key << "init" << YAML::Value << t.init;
    out << YAML::Key << "seed" << YAML::Value << t.seed;
    out << YAML::EndMap;
  }
  out << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

core::Status Behaviour::save(const std::string& path) const {
  if (auto v = validate(); !v) return v;
  return core::writeFileAtomic(path, toYaml());
}

core::Expected<Behaviour> Behaviour::parse(const std::string& yamlText, const std::string& file) {
  auto parsed = core::parseYaml(yamlText, file);
  if (!parsed) return parsed.error();
  const YAML::Node root = *parsed;
  try {
    Behaviour b;
    b.file = file;
    core::ParamReader r(root, file, "");
    int format = 0;
    std::string latnavVersion;
    r.require("format_version", format, "format version 1", [](int v) { return v == kFormatVersion; })
        .get("latnav_version", latnavVersion, "a version string")
        .require("name", b.name, "a behaviour name", [](const std::string& s) { return !s.empty(); })
        .allow("model")
        .allow("primitive_terms")
        .allow("heading_features")
        .allow("feature_set")
        .allow("weights")
        .allow("training");
    if (auto s = r.finish(); !s) return s.error();
    if (const YAML::Node model = root["model"]) {
      core::ParamReader m(model, file, "model");
      std::string form;
      m.get("kind", b.model, "grid or lattice", [](const std::string& s) { return s == "grid" || s == "lattice"; });
      // The floor: the grid learner's 3; a lattice behaviour's any number in (0, 4.9e8].
      const bool lattice = b.model == "lattice";
      m.get("min_step_cost", b.minStepCost,
            lattice ? "a number in (0, 4.9e8] (the lattice model's floor per cell length)" : "3 (the grid learner's floor)",
            [lattice](double v) { return lattice ? v > 0.0 && v <= kMaxTerm : v == kMinStepCost; });
      const std::string expected = "'" + costForm(b.minStepCost) + "' (the model latnav learns, with min_step_cost " +
                                   core::formatExact(b.minStepCost) + ")";
      const double floor = b.minStepCost;
      m.get("cost_per_cell", form, expected.c_str(), [floor](const std::string& s) { return s == costForm(floor); });
      if (b.model == "lattice")
        m.require("min_turn_in_place_cost", b.minTurnInPlaceCost, "nats per rad > 0",
                  [](double v) { return v > 0.0 && std::isfinite(v); });
      if (auto s = m.finish(); !s) return s.error();
    }
    const YAML::Node terms = root["primitive_terms"];
    if (b.model == "lattice") {
      if (!terms || !terms.IsMap())
        return core::makeError(file + ": missing key 'primitive_terms' (a lattice behaviour's learned per-primitive terms: " +
                               "length, turn, turn_in_place, reverse)");
      core::ParamReader pr(terms, file, "primitive_terms");
      b.primitiveTerms.assign(kPrimitiveTerms, 0.0);
      for (std::size_t j = 0; j < kPrimitiveTerms; ++j)
        pr.require(primitiveTermName(j), b.primitiveTerms[j], "a number in (0, 4.9e8]",
                   [](double v) { return v > 0.0 && v <= kMaxTerm; });
      if (auto s = pr.finish(); !s) return s.error();
    } else if (terms) {
      return core::makeError(file + ":" + std::to_string(terms.Mark().line + 1) +
                             ": key 'primitive_terms': only a lattice behaviour (model: {kind: lattice}) has them");
    }
    if (const YAML::Node hf = root["heading_features"]) {
      const std::string at = file + ":" + std::to_string(hf.Mark().line + 1);
      if (b.model != "lattice")
        return core::makeError(at + ": key 'heading_features': only a lattice behaviour (model: {kind: lattice}) has them");
      if (!hf.IsMap())
        return core::makeError(at + ": key 'heading_features': expected a mapping of KIND:SOURCE to weight");
      for (const auto& kv : hf) {
        const std::string line = file + ":" + std::to_string(kv.first.Mark().line + 1);
        if (!kv.first.IsScalar()) return core::makeError(line + ": heading_features: expected a name KIND:SOURCE as the key");
        auto spec = HeadingFeatureSpec::parse(kv.first.Scalar());
        if (!spec) return core::makeError(line + ": heading_features: " + spec.error().message);
        double v = 0.0;
        if (!kv.second.IsScalar() || !YAML::convert<double>::decode(kv.second, v) || !(v > 0.0) || !(v <= kMaxTerm))
          return core::makeError(line + ": heading_features: " + spec->name() +
                                 ": expected a term in (0, 4.9e8] (nats per cell length)");
        b.headingFeatures.push_back(*spec);
        b.headingTerms.push_back(v);
      }
    }
    const YAML::Node fs = root["feature_set"];
    if (!fs || !fs.IsMap())
      return core::makeError(file + ": missing key 'feature_set' (expected the behaviour's feature set as a mapping)");
    auto set = perception::FeatureSet::parse(YAML::Dump(fs), file + " (feature_set, line " +
                                                                   std::to_string(fs.Mark().line + 1) + " on)");
    if (!set) return set.error();
    b.featureSet = std::move(*set);
    const auto names = b.featureSet.featureNames();
    const YAML::Node w = root["weights"];
    if (!w || !w.IsMap())
      return core::makeError(file + ": missing key 'weights' (expected a mapping of feature name to weight)");
    core::ParamReader wr(w, file, "weights");
    b.weights.assign(names.size(), 0.0);
    for (std::size_t i = 0; i < names.size(); ++i)
      wr.require(names[i], b.weights[i], "a finite weight within +-1000",
                 [](double v) { return std::isfinite(v) && std::abs(v) <= kMaxWeight; });
    if (auto s = wr.finish(); !s) return s.error();
    if (const YAML::Node t = root["training"]) {
      core::ParamReader tr(t, file, "training");
      TrainingRecord rec;
      double heldOut = 0.0;
      // null: not evaluated (NaN in memory); otherwise a finite number.
      const auto likelihood = [&](const char* key, double& v) {
        if (t[key] && t[key].IsNull()) {
          tr.allow(key);
          v = std::numeric_limits<double>::quiet_NaN();
        } else {
          tr.get(key, v, "a finite number, or null (not evaluated)", [](double x) { return std::isfinite(x); });
        }
      };
      tr.get("demonstrations", rec.demonstrations, "a list of file names")
          .get("iterations", rec.iterations, "an integer >= 0")
          .get("evaluations", rec.evaluations, "an integer >= 0")
          .get("status", rec.status, "a training status")
          .get("seconds", rec.seconds, "seconds >= 0")
          .get("init", rec.init, "random, zeros or a file")
          .get("seed", rec.seed, "an integer seed");
      likelihood("log_likelihood", rec.logLikelihood);
      likelihood("initial_log_likelihood", rec.initialLogLikelihood);
      if (t["held_out_log_likelihood"]) {
        likelihood("held_out_log_likelihood", heldOut);
        rec.heldOutLogLikelihood = heldOut;
      }
      if (auto s = tr.finish(); !s) return s.error();
      b.training = std::move(rec);
    }
    return b;
  } catch (const YAML::Exception& e) {
    return core::makeError(file + ":" + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
}

core::Expected<Behaviour> Behaviour::load(const std::string& path) {
  auto text = core::readFile(path);
  if (!text) return text.error();
  return parse(*text, path);
}

}  // namespace latnav::learn
