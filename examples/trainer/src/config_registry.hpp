// config_registry.hpp — the config's key registry (internal): one entry per dotted key with a
// parser (YAML node → field, validating; throws BadValue) and a printer (field → YAML flow text),
// and the scalar readers both the registry and the parser (config.cpp) use.
#pragma once

#include <yaml-cpp/yaml.h>

#include <functional>
#include <map>
#include <stdexcept>
#include <string>

#include "trainer/config.hpp"

namespace trainer {

/// A value that does not fit its key; the parser adds the key, the place and the value's text.
struct BadValue : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// One YAML flow value from text (a --set or schedule value). @throws BadValue if it is not YAML.
YAML::Node config_parse_flow(const std::string& text);

/// A scalar node as T. @throws BadValue if the node is not a scalar or not a T.
template <typename T>
T config_scalar(const YAML::Node& n) {
  if (!n.IsScalar()) throw BadValue("expected a scalar");
  try {
    return n.as<T>();
  } catch (const YAML::Exception&) {
    throw BadValue("wrong type");
  }
}

/// A finite double. @throws BadValue otherwise.
double config_double(const YAML::Node& n);

/// Shortest of 15 or 17 significant digits that reads back as exactly `v` (0.005, not 0.0050000000000000001).
std::string config_fmt(double v);

/// One key: `set` parses and validates a node into the config, `get` prints the field.
struct ConfigEntry {
  std::function<void(TrainConfig&, const YAML::Node&)> set;
  std::function<std::string(const TrainConfig&)> get;
};

using ConfigRegistry = std::map<std::string, ConfigEntry>;

/// Every key of the config (built once; ordered by key, which is to_yaml's order).
const ConfigRegistry& config_registry();

}  // namespace trainer
