#pragma once
//! ParamReader: strict reading of a YAML mapping into a `struct Params`. Every key read is
//! checked for type and range; keys never read are errors ("unknown key"); every error names
//! the file, the line, the key path, what was expected and what was found. yaml-cpp exceptions
//! never escape. Numbers must be finite; `.inf` is taken only where the expected text documents
//! it (".inf: lethal"). Include this only where configuration is parsed (it pulls in yaml-cpp).
//!
//!   ParamReader r(node, "profiles/baseline.yaml", "layers[2]");
//!   r.get("inflation_radius_m", p.inflationRadius_m, "a radius in metres >= 0", [](double v) { return v >= 0; });
//!   if (auto s = r.finish(); !s) return s.error();
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <functional>
#include <set>
#include <sstream>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include "latnav/core/Expected.hpp"

namespace latnav::core {

//! yaml-cpp keeps one of two equal keys silently; latnav's configuration files must not.
inline Status noRepeatedKeys(const YAML::Node& map, const std::string& file, const std::string& path) {
  if (!map || !map.IsMap()) return Ok{};
  std::set<std::string> keys;
  for (const auto& kv : map) {
    const std::string k = kv.first.Scalar();
    if (!keys.insert(k).second)
      return makeError(file + ":" + std::to_string(kv.first.Mark().line + 1) + ": " + (path.empty() ? k : path + "." + k) +
                       ": key '" + k + "' appears twice");
  }
  return Ok{};
}

class ParamReader {
 public:
  ParamReader(YAML::Node node, std::string file, std::string path)
      : node_(std::move(node)), file_(std::move(file)), path_(std::move(path)) {
    if (node_ && !node_.IsNull() && !node_.IsMap()) fail(node_, "", "a mapping of keys to values", text(node_));
  }

  //! Where a node is, for messages: "file:line: path".
  std::string where(const YAML::Node& n, const std::string& key = "") const {
    std::string p = path_.empty() ? key : (key.empty() ? path_ : path_ + "." + key);
    const int line = n ? n.Mark().line + 1 : 0;
    return file_ + (line > 0 ? ":" + std::to_string(line) : "") + ": " + p;
  }

  //! Optional key: leaves `out` (its default) untouched when absent.
  template <typename T, typename Check = std::nullptr_t>
  ParamReader& get(const std::string& key, T& out, const char* expected, Check check = nullptr) {
    seen_.insert(key);
    if (!error_.empty() || !node_ || !node_.IsMap()) return *this;
    const YAML::Node v = node_[key];
    if (!v) return *this;
    read(key, v, out, expected, check);
    return *this;
  }
  template <typename T, typename Check = std::nullptr_t>
  ParamReader& require(const std::string& key, T& out, const char* expected, Check check = nullptr) {
    seen_.insert(key);
    if (!error_.empty()) return *this;
    if (!node_ || !node_.IsMap() || !node_[key]) {
      error_ = where(node_) + ": missing key '" + key + "' (expected " + expected + ")";
      return *this;
    }
    read(key, node_[key], out, expected, check);
    return *this;
  }
  //! Marks a key as known without reading it (for keys handled elsewhere).
  ParamReader& allow(const std::string& key) {
    seen_.insert(key);
    return *this;
  }
  //! The key's node; undefined (false) when absent, also when this reader's node is itself absent
  //! or not a mapping (a default YAML::Node would be a defined null, and test true).
  YAML::Node child(const std::string& key) const {
    return node_ && node_.IsMap() ? node_[key] : YAML::Node(YAML::NodeType::Undefined);
  }
  const std::string& file() const { return file_; }
  const std::string& path() const { return path_; }
  bool ok() const { return error_.empty(); }
  void fail(const YAML::Node& n, const std::string& key, const std::string& expected, const std::string& actual) {
    if (error_.empty()) error_ = where(n, key) + ": expected " + expected + ", got '" + actual + "'";
  }

  //! The first error, or an unknown key.
  Status finish() {
    if (!error_.empty()) return makeError(error_);
    if (auto repeated = noRepeatedKeys(node_, file_, path_); !repeated) return repeated;
    if (node_ && node_.IsMap()) {
      for (const auto& kv : node_) {
        const std::string k = kv.first.Scalar();
        if (!seen_.count(k)) {
          std::string known;
          for (const auto& s : seen_) known += (known.empty() ? "" : ", ") + s;
          return makeError(where(kv.first, k) + ": unknown key '" + k + "' (expected one of: " + known + ")");
        }
      }
    }
    return Ok{};
  }

  static std::string text(const YAML::Node& n) {
    if (!n) return "<missing>";
    if (n.IsScalar()) return n.Scalar();
    std::ostringstream ss;
    ss << YAML::Dump(n);
    std::string s = ss.str();
    for (char& c : s)
      if (c == '\n') c = ' ';
    return s;
  }

 private:
  template <typename T, typename Check>
  void read(const std::string& key, const YAML::Node& v, T& out, const char* expected, Check check) {
    T value{};
    try {
      if constexpr (std::is_same_v<T, bool>) {
        if (!v.IsScalar()) throw YAML::Exception(v.Mark(), "not a scalar");
        const std::string s = v.Scalar();
        if (s == "true" || s == "True") value = true;
        else if (s == "false" || s == "False") value = false;
        else throw YAML::Exception(v.Mark(), "not a bool");
      } else if constexpr (std::is_floating_point_v<T>) {
        if (!v.IsScalar()) throw YAML::Exception(v.Mark(), "not a scalar");
        const std::string s = v.Scalar();
        if (s == ".inf" || s == "inf" || s == "+.inf" || s == ".Inf" || s == ".INF") {
          // Only keys whose expected text documents it (e.g. "a cost >= 0 (.inf: lethal)").
          if (std::string_view(expected).find(".inf") == std::string_view::npos)
            throw YAML::Exception(v.Mark(), "not finite");
          value = std::numeric_limits<T>::infinity();
        } else {
          value = v.as<T>();
          if (!std::isfinite(value)) throw YAML::Exception(v.Mark(), "not finite");
        }
      } else {
        value = v.as<T>();
      }
    } catch (const YAML::Exception&) {
      fail(v, key, expected, text(v));
      return;
    }
    if constexpr (!std::is_same_v<Check, std::nullptr_t>) {
      if (!check(value)) {
        fail(v, key, expected, text(v));
        return;
      }
    }
    out = value;
  }

  YAML::Node node_;
  std::string file_, path_;
  std::set<std::string> seen_;
  std::string error_;
};

//! Parses YAML text; the error names `source` and the line of a syntax error.
inline Expected<YAML::Node> parseYaml(const std::string& text, const std::string& source) {
  try {
    return YAML::Load(text);
  } catch (const YAML::Exception& e) {
    return makeError(source + ":" + std::to_string(e.mark.line + 1) + ": malformed YAML: " + e.msg);
  }
}

//! Loads a YAML file; the error names the file and line of a syntax error.
inline Expected<YAML::Node> loadYamlFile(const std::string& path) {
  try {
    return YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    return makeError(path + ": cannot open");
  } catch (const YAML::Exception& e) {
    return makeError(path + ":" + std::to_string(e.mark.line + 1) + ": malformed YAML: " + e.msg);
  }
}

}  // namespace latnav::core
