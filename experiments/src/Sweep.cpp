#include "latnav/experiments/Sweep.hpp"

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <limits>
#include <random>
#include <sstream>

#include "latnav/core/AtomicFile.hpp"
#include "latnav/core/Format.hpp"
#include "latnav/core/JsonNesting.hpp"
#include "latnav/core/Version.hpp"
#include "latnav/core/YamlParams.hpp"

namespace latnav::experiments {

namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr const char* kPaperBehaviours[] = {"edge_of_road", "covert", "zod", "online"};

double unixNow() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

//! A number in the sweep's tables: `digits` decimals, "--" for none (NaN, infinite).
std::string fmt(double v, int digits = 3) { return core::formatFixed(v, digits, "--"); }

json num(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }
double numFrom(const json& j) { return j.is_number() ? j.get<double>() : kNaN; }

std::string absolute(const fs::path& base, const std::string& p) {
  const fs::path path(p);
  return fs::weakly_canonical(path.is_absolute() ? path : base / path).string();
}

// ---- The spec ----

//! "1,2,3" / [1, 2, 3] / "1-10" as seeds.
core::Status readSeeds(const core::ParamReader& r, const YAML::Node& node, std::vector<std::uint64_t>& out) {
  const std::string where = r.where(node, "seeds");
  const std::string expected = "a list of distinct seeds (non-negative integers), e.g. [1, 2, 3] or \"1-10\"";
  if (!node) return core::makeError(r.where(r.child("seeds")) + ": missing key 'seeds' (expected " + expected + ")");
  if (node.IsScalar()) {
    const std::string s = node.Scalar();
    const auto dash = s.find('-');
    if (dash != std::string::npos && dash > 0) {
      std::uint64_t a = 0, b = 0;
      const auto ra = std::from_chars(s.data(), s.data() + dash, a);
      const auto rb = std::from_chars(s.data() + dash + 1, s.data() + s.size(), b);
      if (ra.ec != std::errc{} || ra.ptr != s.data() + dash || rb.ec != std::errc{} || rb.ptr != s.data() + s.size() ||
          b < a || b - a >= 100000)
        return core::makeError(where + ": expected " + expected + " (a range FIRST-LAST, at most 100000 seeds), got '" +
                               s + "'");
      for (std::uint64_t k = a; k <= b; ++k) out.push_back(k);
      return core::Ok{};
    }
    auto parsed = parseSeedList(s, where);
    if (!parsed) return parsed.error();
    out = *parsed;
    return core::Ok{};
  }
  if (!node.IsSequence() || node.size() == 0)
    return core::makeError(where + ": expected " + expected + ", got '" + core::ParamReader::text(node) + "'");
  std::string joined;
  for (std::size_t i = 0; i < node.size(); ++i) {
    if (!node[i].IsScalar())
      return core::makeError(where + "[" + std::to_string(i) + "]: expected a seed, got '" +
                             core::ParamReader::text(node[i]) + "'");
    joined += (i ? "," : "") + node[i].Scalar();
  }
  auto parsed = parseSeedList(joined, where);
  if (!parsed) return parsed.error();
  out = *parsed;
  return core::Ok{};
}

//! An axis' values as a sequence; errors for a missing list or an empty one.
core::Expected<YAML::Node> axisValues(const core::ParamReader& axes, const std::string& key) {
  const YAML::Node v = axes.child(key);
  if (!v.IsSequence() || v.size() == 0)
    return core::makeError(axes.where(v, key) + ": expected a non-empty list of values (one per variant), got '" +
                           core::ParamReader::text(v) + "'");
  return v;
}

template <typename T, typename Check>
core::Expected<std::vector<T>> numberAxis(const core::ParamReader& axes, const std::string& key, const char* expected,
                                          Check check) {
  auto values = axisValues(axes, key);
  if (!values) return values.error();
  std::vector<T> out;
  for (std::size_t i = 0; i < values->size(); ++i) {
    const YAML::Node n = (*values)[i];
    T v{};
    bool ok = n.IsScalar();
    if (ok) {
      try {
        v = n.as<T>();
      } catch (const YAML::Exception&) {
        ok = false;
      }
    }
    if constexpr (std::is_floating_point_v<T>) ok = ok && std::isfinite(v);
    if (!ok || !check(v))
      return core::makeError(axes.where(n, key + "[" + std::to_string(i) + "]") + ": expected " + expected + ", got '" +
                             core::ParamReader::text(n) + "'");
    out.push_back(v);
  }
  return out;
}

core::Expected<std::string> existingPath(const core::ParamReader& r, const YAML::Node& n, const std::string& key,
                                         const fs::path& base, bool folder) {
  if (!n.IsScalar() || n.Scalar().empty())
    return core::makeError(r.where(n, key) + ": expected a " + (folder ? "folder" : "file") + " path, got '" +
                           core::ParamReader::text(n) + "'");
  const std::string p = absolute(base, n.Scalar());
  std::error_code ec;
  if (folder ? !fs::is_directory(p, ec) : !fs::is_regular_file(p, ec))
    return core::makeError(r.where(n, key) + ": " + (folder ? "folder '" : "file '") + n.Scalar() + "' (" + p +
                           ") does not exist");
  return p;
}

//! One axis' settings for the variants it makes: a function applying value i and its label.
struct Axis {
  std::string key;
  std::size_t size = 0;
  std::function<void(SweepVariant&, std::size_t)> apply;
  std::vector<std::string> labels;
};

core::Expected<std::vector<Axis>> readAxes(const YAML::Node& node, const std::string& file, const fs::path& base,
                                           bool custom) {
  std::vector<Axis> axes;
  if (!node) return axes;
  core::ParamReader r(node, file, "axes");
  for (const char* k : {"l2", "survey_m", "iterations", "train_time_s", "profiles", "features", "root"}) r.allow(k);
  if (auto s = r.finish(); !s) return s.error();
  // In the file's order, so the first axis written varies slowest.
  std::vector<std::string> order;
  for (const auto& kv : node) order.push_back(kv.first.Scalar());
  for (const auto& key : order) {
    Axis a;
    a.key = key;
    if (key == "l2" || key == "survey_m" || key == "train_time_s") {
      if (custom && key == "survey_m") return core::makeError(r.where(r.child(key), key) + ": only for suite: paper");
      auto v = key == "survey_m" ? numberAxis<double>(r, key, "0 (no survey) or a lane spacing in [1, 1e6] m",
                                                      [](double x) { return x == 0.0 || (x >= 1.0 && x <= 1e6); })
               : key == "l2"     ? numberAxis<double>(r, key, "a ridge penalty in [0, 1e6]",
                                                      [](double x) { return x >= 0.0 && x <= 1e6; })
                                 : numberAxis<double>(r, key, "a time limit in (0, 1e6] s",
                                                      [](double x) { return x > 0.0 && x <= 1e6; });
      if (!v) return v.error();
      a.size = v->size();
      for (double x : *v) a.labels.push_back(key + "=" + core::formatG(x));
      auto values = *v;
      a.apply = [key, values](SweepVariant& sv, std::size_t i) {
        (key == "l2" ? sv.l2 : key == "survey_m" ? sv.survey_m : sv.trainTime_s) = values[i];
      };
    } else if (key == "iterations") {
      auto v = numberAxis<int>(r, key, "an iteration count in [1, 100000]", [](int x) { return x >= 1 && x <= 100000; });
      if (!v) return v.error();
      a.size = v->size();
      for (int x : *v) a.labels.push_back("iterations=" + std::to_string(x));
      auto values = *v;
      a.apply = [values](SweepVariant& sv, std::size_t i) { sv.iterations = values[i]; };
    } else if (key == "profiles" || key == "root") {
      auto values = axisValues(r, key);
      if (!values) return values.error();
      std::vector<std::vector<std::string>> lists;
      for (std::size_t i = 0; i < values->size(); ++i) {
        const YAML::Node n = (*values)[i];
        const std::string at = key + "[" + std::to_string(i) + "]";
        std::vector<std::string> list;
        std::string label;
        if (key == "root") {
          auto p = existingPath(r, n, at, base, true);
          if (!p) return p.error();
          list.push_back(*p);
          label = "root=" + n.Scalar();
        } else {
          if (!n.IsSequence())
            return core::makeError(r.where(n, at) + ": expected a list of profile files ([] for none), got '" +
                                   core::ParamReader::text(n) + "'");
          for (std::size_t k = 0; k < n.size(); ++k) {
            auto p = existingPath(r, n[k], at + "[" + std::to_string(k) + "]", base, false);
            if (!p) return p.error();
            list.push_back(*p);
            label += (label.empty() ? "" : "+") + fs::path(n[k].Scalar()).stem().string();
          }
          label = "profiles=" + (label.empty() ? std::string("none") : label);
        }
        lists.push_back(list);
        a.labels.push_back(label);
      }
      a.size = lists.size();
      a.apply = [key, lists](SweepVariant& sv, std::size_t i) {
        if (key == "root") sv.root = lists[i].front();
        else sv.extraProfiles = lists[i];
      };
    } else {  // features
      auto values = axisValues(r, key);
      if (!values) return values.error();
      std::vector<std::map<std::string, std::string>> sets;
      for (std::size_t i = 0; i < values->size(); ++i) {
        const YAML::Node n = (*values)[i];
        const std::string at = "features[" + std::to_string(i) + "]";
        std::map<std::string, std::string> set;
        std::string label;
        if (custom) {
          auto p = existingPath(r, n, at, base, false);
          if (!p) return p.error();
          set["custom"] = *p;
          label = fs::path(n.Scalar()).stem().string();
        } else {
          if (!n.IsMap())
            return core::makeError(r.where(n, at) +
                                   ": expected a mapping of behaviour to feature set file, e.g. {covert: my_covert.yaml} "
                                   "({} for the suite's own), got '" +
                                   core::ParamReader::text(n) + "'");
          for (const auto& kv : n) {
            const std::string b = kv.first.Scalar();
            if (b != "edge_of_road" && b != "covert" && b != "zod")
              return core::makeError(r.where(kv.first, at + "." + b) + ": expected a behaviour of the suite (edge_of_road, "
                                     "covert, zod), got '" + b + "'");
            auto p = existingPath(r, kv.second, at + "." + b, base, false);
            if (!p) return p.error();
            set[b] = *p;
            label += (label.empty() ? "" : "+") + b + ":" + fs::path(kv.second.Scalar()).stem().string();
          }
        }
        sets.push_back(set);
        a.labels.push_back("features=" + (label.empty() ? std::string("suite") : label));
      }
      a.size = sets.size();
      a.apply = [sets](SweepVariant& sv, std::size_t i) { sv.featureSets = sets[i]; };
    }
    axes.push_back(std::move(a));
  }
  return axes;
}

core::Expected<std::vector<std::pair<std::string, std::string>>> readPairs(const core::ParamReader& r,
                                                                            const std::string& key) {
  std::vector<std::pair<std::string, std::string>> out;
  const YAML::Node n = r.child(key);
  if (!n) return out;
  if (!n.IsSequence())
    return core::makeError(r.where(n, key) + ": expected a list of FROM:TO waypoint pairs, got '" +
                           core::ParamReader::text(n) + "'");
  for (std::size_t i = 0; i < n.size(); ++i) {
    const std::string s = n[i].IsScalar() ? n[i].Scalar() : "";
    const auto colon = s.find(':');
    if (colon == std::string::npos || colon == 0 || colon + 1 == s.size() || s.find(':', colon + 1) != std::string::npos)
      return core::makeError(r.where(n[i], key + "[" + std::to_string(i) + "]") +
                             ": expected FROM:TO waypoint names, got '" + core::ParamReader::text(n[i]) + "'");
    out.push_back({s.substr(0, colon), s.substr(colon + 1)});
  }
  return out;
}

core::Status readCustom(const YAML::Node& node, const std::string& file, const fs::path& base,
                        CustomExperimentOptions& o) {
  core::ParamReader r(node, file, "custom");
  std::string world, features, behaviour = toString(o.behaviour);
  r.require("world", world, "a world folder (latnav sim world)");
  r.require("features", features, "a feature set file");
  r.get("behaviour", behaviour, "the demonstrator's behaviour: edge_of_road, covert or zod");
  r.get("trials", o.trials, "a trial count in [1, 1000]", [](int v) { return v >= 1 && v <= 1000; });
  r.get("name", o.name, "the experiment's name in the report");
  r.get("iterations", o.trainIterations, "an iteration count in [1, 100000]", [](int v) { return v >= 1 && v <= 100000; });
  r.allow("demos").allow("demo_csv").allow("sites");
  if (auto s = r.finish(); !s) return s;
  auto w = existingPath(r, r.child("world"), "world", base, true);
  if (!w) return w.error();
  auto f = existingPath(r, r.child("features"), "features", base, false);
  if (!f) return f.error();
  o.world = *w, o.featureSet = *f;
  auto b = sim::parseDemoBehaviour(behaviour);
  if (!b) return core::makeError(r.where(r.child("behaviour"), "behaviour") + ": " + b.error().message);
  o.behaviour = *b;
  auto demos = readPairs(r, "demos");
  if (!demos) return demos.error();
  auto sites = readPairs(r, "sites");
  if (!sites) return sites.error();
  o.demoPairs = *demos, o.sites = *sites;
  if (const YAML::Node csv = r.child("demo_csv"); csv) {
    if (!csv.IsSequence())
      return core::makeError(r.where(csv, "demo_csv") + ": expected a list of trajectory CSV files, got '" +
                             core::ParamReader::text(csv) + "'");
    for (std::size_t i = 0; i < csv.size(); ++i) {
      auto p = existingPath(r, csv[i], "demo_csv[" + std::to_string(i) + "]", base, false);
      if (!p) return p.error();
      o.demoFiles.push_back(*p);
    }
  }
  if (o.sites.empty()) return core::makeError(r.where(node) + ": expected at least one site in 'sites', got none");
  if (o.demoPairs.empty() && o.demoFiles.empty())
    return core::makeError(r.where(node) + ": expected demonstrations in 'demos' or 'demo_csv', got none");
  return core::Ok{};
}

core::Status readSlurm(const YAML::Node& node, const std::string& file, SlurmSettings& s) {
  core::ParamReader r(node, file, "slurm");
  r.get("partition", s.partition, "a partition name");
  r.get("time", s.time, "a time limit per task as Slurm takes it, e.g. \"02:00:00\"");
  r.get("mem", s.mem, "memory per task as Slurm takes it, e.g. 4G");
  r.get("account", s.account, "an account name");
  r.get("latnav", s.latnav, "the latnav binary the tasks run (a path on the compute nodes)");
  r.get("cpus_per_task", s.cpusPerTask, "a CPU count in [1, 1024]", [](int v) { return v >= 1 && v <= 1024; });
  r.get("max_parallel", s.maxParallel, "the most tasks running at once (0: no limit)",
        [](int v) { return v >= 0 && v <= 1000000; });
  r.get("extra", s.extra, "a list of further sbatch options, e.g. [\"--qos=normal\"]");
  if (auto st = r.finish(); !st) return st;
  for (const std::string* v : {&s.partition, &s.time, &s.mem, &s.account})
    if (v->find_first_of("\n\r") != std::string::npos)
      return core::makeError(r.where(node) + ": a value holds a line break; expected one line");
  for (const auto& e : s.extra)
    if (e.rfind("--", 0) != 0 || e.find_first_of("\n\r") != std::string::npos)
      return core::makeError(r.where(r.child("extra"), "extra") + ": expected sbatch options starting with --, got '" +
                             e + "'");
  return core::Ok{};
}

}  // namespace

core::Expected<SweepSpec> parseSweepSpec(const std::string& yamlText, const std::string& source,
                                         const std::string& baseDir, const std::string& defaultRoot) {
  auto node = core::parseYaml(yamlText, source);
  if (!node) return node.error();
  const fs::path base = baseDir.empty() ? fs::current_path() : fs::path(baseDir);
  SweepSpec spec;
  spec.file = source;
  core::ParamReader r(*node, source, "");
  std::string suite;
  r.require("suite", suite, "paper or custom", [](const std::string& s) { return s == "paper" || s == "custom"; });
  r.get("quick", spec.quick, "true or false");
  r.allow("seeds").allow("behaviours").allow("axes").allow("custom").allow("slurm");
  if (auto s = r.finish(); !s) return s.error();
  if (!node->IsMap()) return core::makeError(source + ": expected a mapping (suite, seeds, ...), got none");
  spec.custom = suite == "custom";
  if (auto s = readSeeds(r, r.child("seeds"), spec.seeds); !s) return s.error();
  if (spec.custom) {
    if (r.child("behaviours"))
      return core::makeError(r.where(r.child("behaviours"), "behaviours") +
                             ": only for suite: paper (a custom experiment has one behaviour, custom.behaviour)");
    if (!r.child("custom"))
      return core::makeError(source + ": suite: custom needs a 'custom' mapping (world, features, demos, sites)");
    if (spec.quick) return core::makeError(r.where(r.child("quick"), "quick") + ": only for suite: paper");
    if (auto s = readCustom(r.child("custom"), source, base, spec.customOptions); !s) return s.error();
    spec.behaviours = {"custom"};
  } else {
    if (r.child("custom"))
      return core::makeError(r.where(r.child("custom"), "custom") + ": only for suite: custom");
    const YAML::Node b = r.child("behaviours");
    if (!b) {
      spec.behaviours.assign(std::begin(kPaperBehaviours), std::end(kPaperBehaviours));
    } else {
      if (!b.IsSequence() || b.size() == 0)
        return core::makeError(r.where(b, "behaviours") + ": expected a list of edge_of_road, covert, zod, online, got '" +
                               core::ParamReader::text(b) + "'");
      for (std::size_t i = 0; i < b.size(); ++i) {
        const std::string name = b[i].IsScalar() ? b[i].Scalar() : core::ParamReader::text(b[i]);
        if (std::none_of(std::begin(kPaperBehaviours), std::end(kPaperBehaviours), [&](const char* k) { return name == k; }))
          return core::makeError(r.where(b[i], "behaviours[" + std::to_string(i) + "]") +
                                 ": expected one of edge_of_road, covert, zod, online, got '" + name + "'");
        if (std::find(spec.behaviours.begin(), spec.behaviours.end(), name) != spec.behaviours.end())
          return core::makeError(r.where(b[i], "behaviours[" + std::to_string(i) + "]") + ": '" + name +
                                 "' is given twice");
        spec.behaviours.push_back(name);
      }
    }
  }
  if (const YAML::Node s = r.child("slurm"); s)
    if (auto st = readSlurm(s, source, spec.slurm); !st) return st.error();
  auto axes = readAxes(r.child("axes"), source, base, spec.custom);
  if (!axes) return axes.error();
  // The product, first axis slowest.
  std::size_t count = 1;
  for (const auto& a : *axes) {
    count *= a.size;
    if (count > 100000) return core::makeError(source + ": axes: more than 100000 variants; expected a smaller product");
  }
  const std::string root = defaultRoot.empty() ? std::string() : absolute(fs::current_path(), defaultRoot);
  for (std::size_t v = 0; v < count; ++v) {
    SweepVariant sv;
    sv.root = root;
    std::size_t rest = v;
    std::vector<std::size_t> pick(axes->size());
    for (std::size_t k = axes->size(); k-- > 0;) pick[k] = rest % (*axes)[k].size, rest /= (*axes)[k].size;
    for (std::size_t k = 0; k < axes->size(); ++k) {
      (*axes)[k].apply(sv, pick[k]);
      sv.label += (sv.label.empty() ? "" : ", ") + (*axes)[k].labels[pick[k]];
    }
    if (sv.label.empty()) sv.label = "defaults";
    spec.variants.push_back(std::move(sv));
  }
  if (spec.seeds.size() * spec.behaviours.size() * spec.variants.size() > 1000000)
    return core::makeError(source + ": more than 1000000 cells; expected a smaller sweep");
  return spec;
}

core::Expected<SweepSpec> loadSweepSpec(const std::string& file, const std::string& defaultRoot) {
  auto text = core::readFile(file);
  if (!text) return text.error();
  return parseSweepSpec(*text, file, fs::absolute(file).parent_path().string(), defaultRoot);
}

// ---- Cells ----

namespace {

json variantOptions(const SweepVariant& v) {
  json j{{"root", v.root}, {"profiles", v.extraProfiles}, {"feature_sets", v.featureSets}};
  j["l2"] = v.l2 ? json(*v.l2) : json(nullptr);
  j["survey_m"] = v.survey_m ? json(*v.survey_m) : json(nullptr);
  j["train_time_s"] = v.trainTime_s ? json(*v.trainTime_s) : json(nullptr);
  j["iterations"] = v.iterations ? json(*v.iterations) : json(nullptr);
  return j;
}

json pairsJson(const std::vector<std::pair<std::string, std::string>>& pairs) {
  json a = json::array();
  for (const auto& [f, t] : pairs) a.push_back(f + ":" + t);
  return a;
}

std::vector<std::pair<std::string, std::string>> pairsFrom(const json& a) {
  std::vector<std::pair<std::string, std::string>> out;
  for (const auto& s : a) {
    const std::string t = s.get<std::string>();
    const auto colon = t.find(':');
    out.push_back({t.substr(0, colon), colon == std::string::npos ? "" : t.substr(colon + 1)});
  }
  return out;
}

std::vector<std::string> onlyFor(const std::string& behaviour) {
  if (behaviour == "edge_of_road") return {"edge_of_road_a", "edge_of_road_b"};
  return {behaviour};
}

json slurmJson(const SlurmSettings& s) {
  return {{"partition", s.partition}, {"time", s.time}, {"mem", s.mem}, {"account", s.account},
          {"latnav", s.latnav}, {"cpus_per_task", s.cpusPerTask}, {"max_parallel", s.maxParallel}, {"extra", s.extra}};
}

SlurmSettings slurmFrom(const json& j) {
  SlurmSettings s;
  s.partition = j.value("partition", ""), s.time = j.value("time", s.time), s.mem = j.value("mem", s.mem);
  s.account = j.value("account", ""), s.latnav = j.value("latnav", "");
  s.cpusPerTask = j.value("cpus_per_task", 1), s.maxParallel = j.value("max_parallel", 0);
  s.extra = j.value("extra", std::vector<std::string>{});
  return s;
}

}  // namespace

std::vector<SweepCell> sweepCells(const SweepSpec& spec) {
  std::vector<SweepCell> cells;
  for (std::size_t v = 0; v < spec.variants.size(); ++v)
    for (const auto& behaviour : spec.behaviours)
      for (const auto seed : spec.seeds) {
        SweepCell c;
        c.index = cells.size();
        c.variant = v;
        c.seed = seed;
        c.behaviour = behaviour;
        c.name = "v" + std::to_string(v) + "-" + behaviour + "-s" + std::to_string(seed);
        json o = variantOptions(spec.variants[v]);
        o["suite"] = spec.custom ? "custom" : "paper";
        o["quick"] = spec.quick;
        o["seed"] = seed;
        if (spec.custom) {
          const auto& x = spec.customOptions;
          o["custom"] = {{"world", x.world}, {"features", x.featureSet}, {"behaviour", toString(x.behaviour)},
                         {"name", x.name}, {"demos", pairsJson(x.demoPairs)}, {"demo_csv", x.demoFiles},
                         {"sites", pairsJson(x.sites)}, {"trials", x.trials}, {"iterations", x.trainIterations}};
        } else {
          o["only"] = onlyFor(behaviour);
        }
        c.options = o.dump();  // nlohmann's objects are ordered by key: canonical
        cells.push_back(std::move(c));
      }
  return cells;
}

namespace {

json planJson(const SweepPlan& p) {
  json j{{"latnav_version", kVersion}, {"format", "latnav_sweep"}, {"format_version", 1}, {"spec", p.specFile},
         {"quick", p.quick}, {"custom", p.custom}, {"variants", p.variantLabels}, {"slurm", slurmJson(p.slurm)}};
  j["cells"] = json::array();
  for (const auto& c : p.cells)
    j["cells"].push_back({{"index", c.index}, {"name", c.name}, {"variant", c.variant}, {"seed", c.seed},
                          {"behaviour", c.behaviour}, {"options", json::parse(c.options)}});
  return j;
}

fs::path cellFolder(const std::string& dir, const SweepCell& c) { return fs::path(dir) / "cells" / c.name; }

core::Expected<json> readJsonFile(const std::string& path) {
  auto text = core::readFile(path);
  if (!text) return text.error();
  if (const auto deep = core::jsonNestingExcess(*text))
    return core::makeError(path + ":" + std::to_string(deep->line) + ":" + std::to_string(deep->column) +
                           ": nested deeper than " + std::to_string(core::kMaxJsonDepth) + " levels");
  try {
    return json::parse(*text);
  } catch (const json::exception& e) {
    return core::makeError(path + ": malformed JSON: " + e.what());
  }
}

}  // namespace

core::Expected<SweepPlan> writeSweepPlan(const SweepSpec& spec, const std::string& dir) {
  SweepPlan p;
  p.specFile = spec.file;
  p.quick = spec.quick;
  p.custom = spec.custom;
  for (const auto& v : spec.variants) p.variantLabels.push_back(v.label);
  p.cells = sweepCells(spec);
  p.slurm = spec.slurm;
  std::error_code ec;
  for (const char* sub : {"cells", "logs", "slurm"}) {
    fs::create_directories(fs::path(dir) / sub, ec);
    if (ec) return core::makeError(dir + ": cannot create the sweep folder: " + ec.message());
  }
  if (auto s = core::writeFileAtomic((fs::path(dir) / "sweep.json").string(), planJson(p).dump(2) + "\n"); !s)
    return s.error();
  return p;
}

core::Expected<SweepPlan> readSweepPlan(const std::string& dir) {
  const std::string file = (fs::path(dir) / "sweep.json").string();
  if (!fs::exists(file))
    return core::makeError(dir + ": not a sweep folder (no sweep.json; expected the --out of latnav experiment sweep)");
  auto j = readJsonFile(file);
  if (!j) return j.error();
  try {
    if (j->value("format", "") != "latnav_sweep")
      return core::makeError(file + ": format: expected 'latnav_sweep', got '" + j->value("format", "") + "'");
    SweepPlan p;
    p.specFile = j->at("spec").get<std::string>();
    p.quick = j->at("quick").get<bool>();
    p.custom = j->at("custom").get<bool>();
    p.variantLabels = j->at("variants").get<std::vector<std::string>>();
    p.slurm = slurmFrom(j->at("slurm"));
    for (const auto& c : j->at("cells")) {
      SweepCell cell;
      cell.index = c.at("index").get<std::size_t>();
      cell.name = c.at("name").get<std::string>();
      cell.variant = c.at("variant").get<std::size_t>();
      cell.seed = c.at("seed").get<std::uint64_t>();
      cell.behaviour = c.at("behaviour").get<std::string>();
      cell.options = c.at("options").dump();
      if (cell.index != p.cells.size() || cell.variant >= p.variantLabels.size() ||
          cell.name.find_first_of("/\\") != std::string::npos || cell.name.empty() || cell.name[0] == '.')
        return core::makeError(file + ": cells[" + std::to_string(p.cells.size()) + "]: inconsistent cell (index " +
                               std::to_string(cell.index) + ", name '" + cell.name + "')");
      p.cells.push_back(std::move(cell));
    }
    return p;
  } catch (const json::exception& e) {
    return core::makeError(file + ": expected a sweep written by latnav experiment sweep: " + e.what());
  }
}

const char* toString(CellState s) {
  switch (s) {
    case CellState::Pending: return "pending";
    case CellState::Finished: return "finished";
    case CellState::Failed: return "failed";
    case CellState::Stale: return "stale";
  }
  return "?";
}

namespace {

//! The cell's result, when it is one of this cell's (same options) and complete.
core::Expected<json> cellResult(const std::string& dir, const SweepCell& c) {
  auto j = readJsonFile((cellFolder(dir, c) / "result.json").string());
  if (!j) return j.error();
  if (j->value("format", "") != "latnav_sweep_cell" || !j->contains("options") || !j->contains("report"))
    return core::makeError((cellFolder(dir, c) / "result.json").string() + ": not a complete cell result");
  return j;
}

//! Each cell's state; with `results`, the parsed result of each finished cell (so collect reads
//! every result file once).
std::vector<CellState> classifyCells(const std::string& dir, const SweepPlan& plan, std::vector<json>* results) {
  std::vector<CellState> out;
  if (results) results->assign(plan.cells.size(), json());
  for (std::size_t i = 0; i < plan.cells.size(); ++i) {
    const SweepCell& c = plan.cells[i];
    std::error_code ec;
    const fs::path folder = cellFolder(dir, c);
    if (fs::exists(folder / "result.json", ec)) {
      auto j = cellResult(dir, c);
      if (j && (*j)["options"].dump() == c.options) {
        out.push_back(CellState::Finished);
        if (results) (*results)[i] = std::move(*j);
        continue;
      }
      if (j) {
        out.push_back(CellState::Stale);
        continue;
      }
    }
    out.push_back(fs::exists(folder / "failed.json", ec) ? CellState::Failed : CellState::Pending);
  }
  return out;
}

}  // namespace

std::vector<CellState> sweepCellStates(const std::string& dir, const SweepPlan& plan) {
  return classifyCells(dir, plan, nullptr);
}

core::Expected<CellRun> runSweepCell(const std::string& dir, std::size_t index,
                                     const std::function<void(const std::string&)>& progress) {
  CellRun run;
  run.startedUnix = unixNow();
  auto plan = readSweepPlan(dir);
  if (!plan) return plan.error();
  if (index >= plan->cells.size())
    return core::makeError("cell " + std::to_string(index) + ": expected an index in [0, " +
                           std::to_string(plan->cells.size()) + ") of the sweep in " + dir);
  const SweepCell& c = plan->cells[index];
  const fs::path folder = cellFolder(dir, c);
  std::error_code ec;
  fs::remove(folder / "failed.json", ec);
  fs::remove(folder / "result.json", ec);  // a stale result of other options must not outlive this run
  fs::create_directories(folder, ec);
  if (ec) return core::makeError(folder.string() + ": cannot create the cell folder: " + ec.message());
  const json o = json::parse(c.options);
  const std::string tag = c.name;
  auto say = [&](const std::string& line) {
    if (progress) progress(tag + ": " + line);
  };
  core::Expected<SuiteReport> report = core::makeError("no run");
  if (o.at("suite") == "custom") {
    const json& x = o.at("custom");
    CustomExperimentOptions co;
    co.root = o.at("root").get<std::string>();
    co.out = (folder / "report").string();
    co.world = x.at("world").get<std::string>();
    co.featureSet = o.at("feature_sets").contains("custom") ? o.at("feature_sets").at("custom").get<std::string>()
                                                            : x.at("features").get<std::string>();
    co.name = x.at("name").get<std::string>();
    auto b = sim::parseDemoBehaviour(x.at("behaviour").get<std::string>());
    if (!b) return b.error();
    co.behaviour = *b;
    co.demoPairs = pairsFrom(x.at("demos"));
    co.demoFiles = x.at("demo_csv").get<std::vector<std::string>>();
    co.sites = pairsFrom(x.at("sites"));
    co.trials = x.at("trials").get<int>();
    co.trainIterations = o.at("iterations").is_null() ? x.at("iterations").get<int>() : o.at("iterations").get<int>();
    co.seed = o.at("seed").get<std::uint64_t>();
    co.extraProfiles = o.at("profiles").get<std::vector<std::string>>();
    co.progress = say;
    report = runCustomExperiment(co);
  } else {
    SuiteOptions so;
    so.root = o.at("root").get<std::string>();
    so.out = (folder / "report").string();
    so.quick = o.at("quick").get<bool>();
    so.seed = o.at("seed").get<std::uint64_t>();
    so.only = o.at("only").get<std::vector<std::string>>();
    if (!o.at("l2").is_null()) so.l2 = o.at("l2").get<double>();
    if (!o.at("survey_m").is_null()) so.surveyLaneSpacing_m = o.at("survey_m").get<double>();
    if (!o.at("train_time_s").is_null()) so.trainTimeLimit_s = o.at("train_time_s").get<double>();
    if (!o.at("iterations").is_null()) so.trainIterations = o.at("iterations").get<int>();
    so.extraProfiles = o.at("profiles").get<std::vector<std::string>>();
    so.featureSets = o.at("feature_sets").get<std::map<std::string, std::string>>();
    so.progress = say;
    report = runPaperSuite(so);
  }
  run.finishedUnix = unixNow();
  run.seconds = run.finishedUnix - run.startedUnix;
  if (!report) {
    const json failed{{"format", "latnav_sweep_cell_failure"}, {"cell", c.name}, {"error", report.error().message},
                      {"started_unix", run.startedUnix}, {"finished_unix", run.finishedUnix}};
    (void)core::writeFileAtomic((folder / "failed.json").string(), failed.dump(2) + "\n");
    return core::makeError(c.name + ": " + report.error().message);
  }
  const json result{{"latnav_version", kVersion},     {"format", "latnav_sweep_cell"},
                    {"format_version", 1},            {"cell", c.name},
                    {"index", c.index},               {"options", o},
                    {"started_unix", run.startedUnix}, {"finished_unix", run.finishedUnix},
                    {"seconds", run.seconds},         {"report", json::parse(suiteReportJson(*report))}};
  // Written last: a cell killed before this line leaves no result.
  if (auto s = core::writeFileAtomic((folder / "result.json").string(), result.dump(1) + "\n"); !s) return s.error();
  return run;
}

// ---- The suite report's numbers as JSON ----

namespace {

json summaryJson(const SiteResult::Summary& s) {
  return {{"mean", num(s.mean)},
          {"median", num(s.median)},
          {"best", num(s.best)},
          {"runs", s.runs},
          {"failures", s.failures},
          {"zone_samples", s.zoneSamples},
          {"runs_entering_zones", s.runsEnteringZones},
          {"runs_colliding", s.runsColliding}};
}

SiteResult::Summary summaryFrom(const json& j) {
  SiteResult::Summary s;
  s.mean = numFrom(j.at("mean")), s.median = numFrom(j.at("median")), s.best = numFrom(j.at("best"));
  s.runs = j.at("runs").get<int>(), s.failures = j.at("failures").get<int>();
  s.zoneSamples = j.at("zone_samples").get<std::size_t>();
  s.runsEnteringZones = j.at("runs_entering_zones").get<int>();
  s.runsColliding = j.at("runs_colliding").get<int>();
  return s;
}

}  // namespace

std::string suiteReportJson(const SuiteReport& report) {
  json j{{"seconds", report.seconds}, {"online_ran", report.onlineRan}, {"online_improved", report.onlineImproved},
         {"online_avoids_zones", report.onlineAvoidsZones}, {"online_markdown", report.onlineMarkdown}};
  j["experiments"] = json::array();
  for (const auto& x : report.experiments) {
    json je{{"name", x.name},
            {"title", x.title},
            {"behaviour", toString(x.behaviour)},
            {"world", x.worldName},
            {"seconds", x.seconds},
            {"ioc_better", x.iocBetter},
            {"ioc_avoids_zones", x.iocAvoidsZones},
            {"baseline_enters_zone", x.baselineEntersZone},
            {"ioc_mean_all", num(x.iocMeanAll)},
            {"baseline_mean_all", num(x.baselineMeanAll)},
            {"extra_names", x.extraNames}};
    je["extra_mean_all"] = json::array();
    for (double v : x.extraMeanAll) je["extra_mean_all"].push_back(num(v));
    je["weights"] = json::object();
    const auto names = x.trained.behaviour.featureNames();
    for (std::size_t f = 0; f < names.size() && f < x.trained.behaviour.weights.size(); ++f)
      je["weights"][names[f]] = num(x.trained.behaviour.weights[f]);
    je["sites"] = json::array();
    for (const auto& s : x.sites) {
      json js{{"from", s.from},
              {"to", s.to},
              {"distance_m", num(s.distance_m)},
              {"near_solid_cost", num(s.nearSolidCost)},
              {"far_from_solid_cost", num(s.farFromSolidCost)},
              {"ioc", summaryJson(s.ioc)},
              {"baseline", summaryJson(s.baseline)},
              {"extra_names", s.extraNames}};
      js["extras"] = json::array();
      for (const auto& e : s.extras) js["extras"].push_back(summaryJson(e));
      je["sites"].push_back(js);
    }
    je["paper"] = json::array();
    for (const auto& p : x.paper)
      je["paper"].push_back({{"site", p.site},
                             {"trials", p.trials},
                             {"baseline_mean", num(p.baselineMean)},
                             {"baseline_median", num(p.baselineMedian)},
                             {"baseline_best", num(p.baselineBest)},
                             {"ioc_mean", num(p.iocMean)},
                             {"ioc_median", num(p.iocMedian)},
                             {"ioc_best", num(p.iocBest)}});
    j["experiments"].push_back(je);
  }
  return j.dump();
}

namespace {

core::Expected<SuiteReport> suiteReportFrom(const json& j, const std::string& source) {
  try {
    SuiteReport r;
    r.seconds = numFrom(j.at("seconds"));
    r.onlineRan = j.at("online_ran").get<bool>();
    r.onlineImproved = j.at("online_improved").get<bool>();
    r.onlineAvoidsZones = j.at("online_avoids_zones").get<bool>();
    r.onlineMarkdown = j.at("online_markdown").get<std::string>();
    for (const auto& je : j.at("experiments")) {
      ExperimentOutcome x;
      x.name = je.at("name").get<std::string>();
      x.title = je.at("title").get<std::string>();
      auto b = sim::parseDemoBehaviour(je.at("behaviour").get<std::string>());
      if (!b) return core::makeError(source + ": experiment '" + x.name + "': " + b.error().message);
      x.behaviour = *b;
      x.worldName = je.at("world").get<std::string>();
      x.seconds = numFrom(je.at("seconds"));
      x.iocBetter = je.at("ioc_better").get<bool>();
      x.iocAvoidsZones = je.at("ioc_avoids_zones").get<bool>();
      x.baselineEntersZone = je.at("baseline_enters_zone").get<bool>();
      x.iocMeanAll = numFrom(je.at("ioc_mean_all"));
      x.baselineMeanAll = numFrom(je.at("baseline_mean_all"));
      x.extraNames = je.at("extra_names").get<std::vector<std::string>>();
      for (const auto& v : je.at("extra_mean_all")) x.extraMeanAll.push_back(numFrom(v));
      for (const auto& js : je.at("sites")) {
        SiteResult s;
        s.from = js.at("from").get<std::string>();
        s.to = js.at("to").get<std::string>();
        s.distance_m = numFrom(js.at("distance_m"));
        s.nearSolidCost = numFrom(js.at("near_solid_cost"));
        s.farFromSolidCost = numFrom(js.at("far_from_solid_cost"));
        s.ioc = summaryFrom(js.at("ioc"));
        s.baseline = summaryFrom(js.at("baseline"));
        s.extraNames = js.at("extra_names").get<std::vector<std::string>>();
        for (const auto& e : js.at("extras")) s.extras.push_back(summaryFrom(e));
        x.sites.push_back(std::move(s));
      }
      for (const auto& p : je.at("paper"))
        x.paper.push_back({p.at("site").get<std::string>(), p.at("trials").get<int>(), numFrom(p.at("baseline_mean")),
                           numFrom(p.at("baseline_median")), numFrom(p.at("baseline_best")), numFrom(p.at("ioc_mean")),
                           numFrom(p.at("ioc_median")), numFrom(p.at("ioc_best"))});
      r.experiments.push_back(std::move(x));
    }
    return r;
  } catch (const json::exception& e) {
    return core::makeError(source + ": expected a suite report's numbers (latnav_sweep_cell report): " + e.what());
  }
}

}  // namespace

core::Expected<SuiteReport> suiteReportFromJson(const std::string& text, const std::string& source) {
  if (const auto deep = core::jsonNestingExcess(text))
    return core::makeError(source + ":" + std::to_string(deep->line) + ":" + std::to_string(deep->column) +
                           ": nested deeper than " + std::to_string(core::kMaxJsonDepth) + " levels");
  try {
    return suiteReportFrom(json::parse(text), source);
  } catch (const json::exception& e) {
    return core::makeError(source + ": expected a suite report's numbers (latnav_sweep_cell report): " + e.what());
  }
}

// ---- Statistics ----

MeanInterval bootstrapMeanInterval(const std::vector<double>& values, int resamples, std::uint64_t seed, double level) {
  std::vector<double> v;
  for (double x : values)
    if (std::isfinite(x)) v.push_back(x);
  MeanInterval out;
  out.n = static_cast<int>(v.size());
  if (v.empty()) return out;
  double sum = 0.0;
  for (double x : v) sum += x;
  out.mean = sum / static_cast<double>(v.size());
  if (v.size() == 1 || resamples < 1) {
    out.lo = out.hi = out.mean;
    return out;
  }
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<std::size_t> pick(0, v.size() - 1);
  std::vector<double> means(static_cast<std::size_t>(resamples));
  for (auto& m : means) {
    double s = 0.0;
    for (std::size_t k = 0; k < v.size(); ++k) s += v[pick(rng)];
    m = s / static_cast<double>(v.size());
  }
  std::sort(means.begin(), means.end());
  const double tail = (1.0 - level) / 2.0;
  auto at = [&](double q) {
    const double pos = q * static_cast<double>(means.size() - 1);
    const auto i = static_cast<std::size_t>(std::floor(pos));
    const double f = pos - static_cast<double>(i);
    return i + 1 < means.size() ? means[i] * (1.0 - f) + means[i + 1] * f : means[i];
  };
  out.lo = at(tail);
  out.hi = at(1.0 - tail);
  return out;
}

std::vector<GapStatistics> gapStatistics(const std::vector<std::uint64_t>& seeds, const std::vector<SuiteReport>& reports) {
  std::vector<std::string> names = {"edge_of_road_a", "edge_of_road_b", "covert", "zod"};
  for (const auto& r : reports)
    for (const auto& x : r.experiments)
      if (std::find(names.begin(), names.end(), x.name) == names.end()) names.push_back(x.name);
  std::vector<GapStatistics> out;
  for (const auto& name : names) {
    GapStatistics g;
    g.experiment = name;
    std::vector<const ExperimentOutcome*> outcomes;
    for (std::size_t i = 0; i < reports.size() && i < seeds.size(); ++i)
      for (const auto& x : reports[i].experiments)
        if (x.name == name) {
          if (g.title.empty()) g.title = x.title;
          g.seeds.push_back(seeds[i]);
          g.gaps.push_back(x.baselineMeanAll - x.iocMeanAll);
          if (std::isfinite(x.iocMeanAll) && std::isfinite(x.baselineMeanAll) && x.iocMeanAll < x.baselineMeanAll)
            ++g.seedsIocWins;
          outcomes.push_back(&x);
          break;
        }
    if (outcomes.empty()) continue;
    g.spread = seedSpread(g.gaps);
    g.interval = bootstrapMeanInterval(g.gaps);
    // The paper's gap: its rows' baseline mean - IOC mean, averaged (rows with both numbers).
    double sum = 0.0;
    int count = 0;
    for (const auto& p : outcomes.front()->paper)
      if (std::isfinite(p.baselineMean) && std::isfinite(p.iocMean)) sum += p.baselineMean - p.iocMean, ++count;
    if (count > 0) g.paperGap = sum / count;
    std::size_t rows = 0;
    for (const auto* x : outcomes) rows = std::max(rows, x->sites.size());
    for (std::size_t k = 0; k < rows; ++k) {
      GapStatistics::Row row;
      row.index = k;
      for (const auto* x : outcomes) {
        if (k >= x->sites.size()) continue;
        const auto& s = x->sites[k];
        if (row.paperSite.empty() && k < x->paper.size()) {
          row.paperSite = x->paper[k].site;
          row.paperGap = x->paper[k].baselineMean - x->paper[k].iocMean;
        }
        row.gaps.push_back(s.baseline.mean - s.ioc.mean);
        if (std::isfinite(s.ioc.mean) && std::isfinite(s.baseline.mean) && s.ioc.mean < s.baseline.mean)
          ++row.seedsIocWins;
      }
      row.interval = bootstrapMeanInterval(row.gaps);
      g.rows.push_back(std::move(row));
    }
    out.push_back(std::move(g));
  }
  return out;
}

// ---- Collect ----

namespace {

std::string interval(const MeanInterval& m) {
  if (m.n == 0) return "--";
  if (m.n == 1) return "(one seed)";
  return "[" + fmt(m.lo) + ", " + fmt(m.hi) + "]";
}

json intervalJson(const MeanInterval& m) {
  return {{"mean", num(m.mean)}, {"lo", num(m.lo)}, {"hi", num(m.hi)}, {"n", m.n}};
}

//! Per-site intervals of the gap, one band per variant and experiment: a row per table row, the
//! bootstrap interval as a bar, the mean as a dot, the paper's gap as a cross, zero as a line.
core::Status writeIntervalFigure(const std::vector<SweepCollection::Variant>& variants, const std::string& path) {
  struct Line {
    std::string label;
    MeanInterval m;
    double paper = kNaN;
    bool header = false;
  };
  std::vector<Line> lines;
  double lo = 0.0, hi = 0.0;
  for (const auto& v : variants)
    for (const auto& g : v.statistics) {
      lines.push_back({(variants.size() > 1 ? v.label + ": " : std::string()) + g.experiment + " (all sites)", g.interval,
                       g.paperGap, true});
      for (const auto& r : g.rows)
        lines.push_back({"  row " + std::to_string(r.index + 1) + (r.paperSite.empty() ? "" : " " + r.paperSite),
                         r.interval, r.paperGap, false});
    }
  for (const auto& l : lines)
    for (double x : {l.m.lo, l.m.hi, l.m.mean, l.paper})
      if (std::isfinite(x)) lo = std::min(lo, x), hi = std::max(hi, x);
  if (lines.empty()) return core::Ok{};
  const double span = std::max(hi - lo, 1e-3);
  lo -= 0.05 * span, hi += 0.05 * span;
  const int labelW = 330, plotW = 560, rowH = 22, top = 54, bottom = 56, W = labelW + plotW + 30;
  const int H = top + bottom + rowH * static_cast<int>(lines.size());
  cv::Mat img(H, W, CV_8UC3, cv::Scalar(255, 255, 255));
  auto xOf = [&](double v) { return labelW + static_cast<int>(std::lround((v - lo) / (hi - lo) * plotW)); };
  const auto font = cv::FONT_HERSHEY_SIMPLEX;
  cv::putText(img, "Gap baseline - IOC mean MHD [m] over seeds: 95% bootstrap interval (bar), mean (dot), paper (x)",
              {10, 22}, font, 0.45, {0, 0, 0}, 1, cv::LINE_AA);
  cv::putText(img, "right of 0: IOC closer to the demonstrator's ground truth", {10, 42}, font, 0.42, {90, 90, 90}, 1,
              cv::LINE_AA);
  // Axis ticks.
  const int axisY = top + rowH * static_cast<int>(lines.size()) + 8;
  cv::line(img, {labelW, axisY}, {labelW + plotW, axisY}, {0, 0, 0}, 1);
  const double step = std::pow(10.0, std::floor(std::log10(span / 2.0)));
  for (double t = std::ceil(lo / step) * step; t <= hi; t += step) {
    const int x = xOf(t);
    cv::line(img, {x, axisY}, {x, axisY + 5}, {0, 0, 0}, 1);
    cv::line(img, {x, top - 4}, {x, axisY}, {235, 235, 235}, 1);
    const double tick = std::round(t / step) * step;
    cv::putText(img, core::formatG(std::abs(tick) < 1e-9 ? 0.0 : tick), {x - 10, axisY + 20}, font, 0.4, {0, 0, 0}, 1,
                cv::LINE_AA);
  }
  cv::line(img, {xOf(0.0), top - 4}, {xOf(0.0), axisY}, {0, 0, 0}, 1);
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const auto& l = lines[i];
    const int y = top + rowH * static_cast<int>(i) + rowH / 2;
    if (l.header) cv::rectangle(img, {0, y - rowH / 2}, {W, y + rowH / 2}, {244, 238, 230}, cv::FILLED);
    cv::putText(img, l.label + (l.m.n > 0 ? "  n=" + std::to_string(l.m.n) : ""), {8, y + 5}, font, 0.42, {0, 0, 0}, 1,
                cv::LINE_AA);
    const cv::Scalar colour = l.header ? cv::Scalar(160, 80, 20) : cv::Scalar(200, 120, 40);
    if (std::isfinite(l.m.lo) && std::isfinite(l.m.hi)) {
      cv::line(img, {xOf(l.m.lo), y}, {xOf(l.m.hi), y}, colour, l.header ? 3 : 2, cv::LINE_AA);
      cv::line(img, {xOf(l.m.lo), y - 5}, {xOf(l.m.lo), y + 5}, colour, 1);
      cv::line(img, {xOf(l.m.hi), y - 5}, {xOf(l.m.hi), y + 5}, colour, 1);
    }
    if (std::isfinite(l.m.mean)) cv::circle(img, {xOf(l.m.mean), y}, 4, colour, cv::FILLED, cv::LINE_AA);
    if (std::isfinite(l.paper)) {
      const int x = xOf(l.paper);
      cv::line(img, {x - 4, y - 4}, {x + 4, y + 4}, {30, 30, 200}, 2, cv::LINE_AA);
      cv::line(img, {x - 4, y + 4}, {x + 4, y - 4}, {30, 30, 200}, 2, cv::LINE_AA);
    }
  }
  cv::putText(img, "gap [m]", {labelW + plotW / 2 - 25, axisY + 42}, font, 0.45, {0, 0, 0}, 1, cv::LINE_AA);
  std::vector<unsigned char> png;
  if (!cv::imencode(".png", img, png)) return core::makeError(path + ": cannot encode the figure");
  return core::writeFileAtomic(path, std::string_view(reinterpret_cast<const char*>(png.data()), png.size()));
}

}  // namespace

core::Expected<SweepCollection> collectSweep(const std::string& dir) {
  auto plan = readSweepPlan(dir);
  if (!plan) return plan.error();
  std::vector<json> results;
  const auto states = classifyCells(dir, *plan, &results);
  SweepCollection out;
  // Per variant, per seed (in the order of first appearance): the merged report.
  std::vector<std::vector<std::uint64_t>> seeds(plan->variantLabels.size());
  std::vector<std::vector<SuiteReport>> reports(plan->variantLabels.size());
  for (std::size_t i = 0; i < plan->cells.size(); ++i) {
    const auto& c = plan->cells[i];
    if (states[i] == CellState::Pending) ++out.pending;
    if (states[i] == CellState::Stale) ++out.stale;
    if (states[i] == CellState::Failed) {
      ++out.failed;
      auto f = readJsonFile((cellFolder(dir, c) / "failed.json").string());
      out.failures.push_back(c.name + ": " + (f && f->contains("error") && (*f)["error"].is_string()
                                                  ? (*f)["error"].get<std::string>()
                                                  : std::string("failed (no message)")));
    }
    if (states[i] != CellState::Finished) continue;
    const json& j = results[i];
    auto r = suiteReportFrom(j.at("report"), (cellFolder(dir, c) / "result.json").string());
    if (!r) return r.error();
    ++out.finished;
    out.cellSeconds += numFrom(j["seconds"]);
    auto& vs = seeds[c.variant];
    auto& vr = reports[c.variant];
    const auto at = std::find(vs.begin(), vs.end(), c.seed);
    if (at == vs.end()) {
      vs.push_back(c.seed);
      vr.push_back(std::move(*r));
    } else {
      SuiteReport& merged = vr[static_cast<std::size_t>(at - vs.begin())];
      for (auto& x : r->experiments) merged.experiments.push_back(std::move(x));
      if (r->onlineRan || !r->onlineMarkdown.empty()) {
        merged.onlineRan = r->onlineRan, merged.onlineImproved = r->onlineImproved;
        merged.onlineAvoidsZones = r->onlineAvoidsZones, merged.onlineMarkdown = r->onlineMarkdown;
      }
      merged.seconds += r->seconds;
    }
  }
  if (out.finished == 0) {
    std::string why = std::to_string(out.pending) + " pending, " + std::to_string(out.failed) + " failed, " +
                      std::to_string(out.stale) + " stale";
    if (!out.failures.empty()) why += "; first failure: " + out.failures.front();
    return core::makeError(dir + ": no finished cell to collect (" + why + ")");
  }
  // Each variant's seeds in the sweep's seed order (sorted as the cells list them: ascending by cell).
  std::ostringstream md;
  json j{{"latnav_version", kVersion}, {"format", "latnav_sweep_report"}, {"format_version", 1},
         {"spec", plan->specFile}, {"cells", plan->cells.size()}, {"finished", out.finished}, {"failed", out.failed},
         {"pending", out.pending}, {"stale", out.stale}, {"failures", out.failures}, {"cell_seconds", out.cellSeconds}};
  j["variants"] = json::array();
  md << "# latnav sweep: " << plan->specFile << "\n\n";
  md << "- cells: " << plan->cells.size() << " (" << out.finished << " finished, " << out.failed << " failed, "
     << out.pending << " pending" << (out.stale ? ", " + std::to_string(out.stale) + " stale" : std::string()) << ")"
     << (plan->quick ? "; the reduced suite (--quick)" : "") << "; the finished cells ran " << fmt(out.cellSeconds, 0)
     << " s in all\n";
  md << "- per variant: the pooled report (the tables `latnav experiment run paper --seeds` writes) in variantN/, and "
        "here the gap baseline − IOC mean MHD per seed: mean ± sample sd, a percentile bootstrap 95 % interval of the "
        "mean (10,000 resamples of the seeds, seeded), the seeds where IOC's mean is lower, and the paper's gap (its "
        "table's baseline mean − IOC mean, averaged over its rows). With few seeds the interval is coarse (3 seeds: "
        "at most 10 distinct resample means).\n";
  for (const auto& f : out.failures) md << "- failed: " << f << "\n";
  md << "\n![gap intervals](gap_intervals.png)\n\n";
  for (std::size_t v = 0; v < plan->variantLabels.size(); ++v) {
    SweepCollection::Variant variant;
    variant.label = plan->variantLabels[v];
    // Seeds ascending keeps the pooled tables in the order `--seeds` lists them when given ascending.
    std::vector<std::size_t> order(seeds[v].size());
    for (std::size_t k = 0; k < order.size(); ++k) order[k] = k;
    std::vector<std::uint64_t> specSeeds;
    for (const auto& c : plan->cells)
      if (c.variant == v && std::find(specSeeds.begin(), specSeeds.end(), c.seed) == specSeeds.end())
        specSeeds.push_back(c.seed);
    auto rank = [&](std::uint64_t s) { return std::find(specSeeds.begin(), specSeeds.end(), s) - specSeeds.begin(); };
    std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return rank(seeds[v][a]) < rank(seeds[v][b]); });
    std::vector<SuiteReport> sorted;
    for (std::size_t k : order) variant.seeds.push_back(seeds[v][k]), sorted.push_back(reports[v][k]);
    json jv{{"index", v}, {"label", variant.label}, {"seeds", variant.seeds}};
    md << "## Variant " << v << ": " << variant.label << "\n\n";
    if (variant.seeds.empty()) {
      md << "No finished cell.\n\n";
      j["variants"].push_back(jv);
      out.variants.push_back(std::move(variant));
      continue;
    }
    auto pooled = poolSeedReports(variant.seeds, sorted, plan->quick);
    if (!pooled) return core::makeError(dir + ": variant " + std::to_string(v) + ": " + pooled.error().message);
    const fs::path vdir = fs::path(dir) / ("variant" + std::to_string(v));
    std::error_code ec;
    fs::create_directories(vdir, ec);
    if (auto s = core::writeFileAtomic((vdir / "report.md").string(), pooled->markdown); !s) return s.error();
    if (auto s = core::writeFileAtomic((vdir / "results.json").string(), pooled->resultsJson); !s) return s.error();
    variant.statistics = gapStatistics(variant.seeds, sorted);
    md << "Seeds " ;
    for (std::size_t k = 0; k < variant.seeds.size(); ++k) md << (k ? ", " : "") << variant.seeds[k];
    md << "; pooled report: `variant" << v << "/report.md`.\n\n";
    md << "| experiment | seeds | gap mean ± sd (m) | 95 % interval (m) | IOC wins | paper's gap (m) |\n"
          "|---|---|---|---|---|---|\n";
    json je = json::array();
    for (const auto& g : variant.statistics) {
      md << "| " << g.experiment << " | " << g.interval.n << " | " << fmt(g.spread.mean)
         << (std::isfinite(g.spread.stddev) ? " ± " + fmt(g.spread.stddev) : std::string()) << " | " << interval(g.interval)
         << " | " << g.seedsIocWins << " of " << g.seeds.size() << " | " << fmt(g.paperGap) << " |\n";
      json rows = json::array();
      for (const auto& r : g.rows) {
        json gaps = json::array();
        for (double x : r.gaps) gaps.push_back(num(x));
        rows.push_back({{"row", r.index + 1}, {"paper_site", r.paperSite}, {"gaps", gaps}, {"interval", intervalJson(r.interval)},
                        {"seeds_ioc_wins", r.seedsIocWins}, {"paper_gap", num(r.paperGap)}});
      }
      json gaps = json::array();
      for (double x : g.gaps) gaps.push_back(num(x));
      je.push_back({{"name", g.experiment}, {"title", g.title}, {"seeds", g.seeds}, {"gaps", gaps},
                    {"gap", {{"mean", num(g.spread.mean)}, {"stddev", num(g.spread.stddev)}, {"n", g.spread.n}}},
                    {"interval", intervalJson(g.interval)}, {"seeds_ioc_wins", g.seedsIocWins},
                    {"paper_gap", num(g.paperGap)}, {"rows", rows}});
    }
    md << "\nPer table row (site k of each seed's table):\n\n"
          "| experiment | row | paper site | seeds | gap mean (m) | 95 % interval (m) | IOC wins | paper's gap (m) |\n"
          "|---|---|---|---|---|---|---|---|\n";
    for (const auto& g : variant.statistics)
      for (const auto& r : g.rows)
        md << "| " << g.experiment << " | " << r.index + 1 << " | " << (r.paperSite.empty() ? "-" : r.paperSite) << " | "
           << r.interval.n << " | " << fmt(r.interval.mean) << " | " << interval(r.interval) << " | " << r.seedsIocWins
           << " of " << r.gaps.size() << " | " << fmt(r.paperGap) << " |\n";
    md << "\n";
    jv["experiments"] = je;
    jv["pooled"] = json::parse(pooled->resultsJson);
    j["variants"].push_back(jv);
    variant.pooled = std::move(*pooled);
    out.variants.push_back(std::move(variant));
  }
  out.markdown = md.str();
  out.resultsJson = j.dump(2) + "\n";
  if (auto s = writeIntervalFigure(out.variants, (fs::path(dir) / "gap_intervals.png").string()); !s) return s.error();
  if (auto s = core::writeFileAtomic((fs::path(dir) / "report.md").string(), out.markdown); !s) return s.error();
  if (auto s = core::writeFileAtomic((fs::path(dir) / "results.json").string(), out.resultsJson); !s) return s.error();
  return out;
}

}  // namespace latnav::experiments
