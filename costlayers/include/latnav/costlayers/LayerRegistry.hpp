#pragma once
//! LayerRegistry: creates cost layers by type name from YAML, so a profile lists its layers
//! with their parameters. Built-in types: static, inflation, unknown (log_odds and reward are
//! registered by the modules that define them). Unknown types and unknown keys are errors that
//! name the file, line, key and the valid choices. Includes yaml-cpp: include it only where
//! profiles are parsed.
//!
//!   LayerRegistry reg = LayerRegistry::withBuiltins();
//!   auto layer = reg.create(yamlNode, {footprint, "profiles/", "profiles/baseline.yaml"}, "layers[0]");
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "latnav/core/Polygon.hpp"
#include "latnav/core/YamlParams.hpp"
#include "latnav/costlayers/CostLayer.hpp"

namespace latnav::costlayers {

struct LayerContext {
  core::Polygon footprint;  //!< the vehicle's, for inflation radii
  std::string baseDir;      //!< relative file names are resolved against this folder
  std::string file;         //!< the YAML file, for messages
};

//! Reads the type's parameters from `params` (keys other than name, type and combine) and
//! returns the layer; ParamReader::finish() is called by the registry.
using LayerFactory = std::function<core::Expected<std::unique_ptr<CostLayer>>(
    const std::string& name, CombineRule combine, core::ParamReader& params, const LayerContext& context)>;

class LayerRegistry {
 public:
  static LayerRegistry withBuiltins();
  void add(const std::string& type, CombineRule defaultCombine, LayerFactory factory);
  bool has(const std::string& type) const { return factories_.count(type) > 0; }
  std::vector<std::string> types() const;
  //! `node`: {name, type, [combine], ...parameters}; `path` names it in messages ("layers[2]").
  core::Expected<std::unique_ptr<CostLayer>> create(const YAML::Node& node, const LayerContext& context,
                                                    const std::string& path) const;

 private:
  struct Entry {
    CombineRule defaultCombine;
    LayerFactory factory;
  };
  std::map<std::string, Entry> factories_;
};

}  // namespace latnav::costlayers
