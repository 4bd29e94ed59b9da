// Every key of the configuration, described once: its name, the values it takes, its field
// in Config and what it sets. The reader (config.cpp) reads and checks each key through
// this table, the resolved TOML writes each from it, and the README's key table is
// generated from it (`rheodem keys`; tests/config/test_config.cpp holds the README to it).
// Keys whose values need reading of their own (strings or arrays of several forms,
// alternatives that set another key, values read only in some modes) are `special`: the
// table still describes them, config.cpp reads and writes them.
#pragma once

#include <cstdint>
#include <limits>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "config/config.hpp"

namespace rheodem {

struct ConfigKey {
  enum class Kind { real, integer, boolean, text, choice, special };
  using Field = std::variant<std::monostate, double& (*)(Config&), int& (*)(Config&),
                             std::uint64_t& (*)(Config&), bool& (*)(Config&), std::string& (*)(Config&)>;

  std::string name;  // "section.key"
  Kind kind = Kind::special;
  // real: the interval (hi infinite: unbounded); integer: [int_lo, int_hi].
  double lo = 0.0, hi = std::numeric_limits<double>::infinity();
  bool lo_open = false, hi_open = true;
  long long int_lo = 0, int_hi = 0;
  std::vector<std::string> choices;  // choice
  std::string expected;              // what a value must be, in messages (real, integer)
  std::string meaning;               // what it sets (the README's table)
  Field field;                       // the Config field (not for special keys)
  // A key of a law outside the paper's model: part of a run's identity (its trajectory
  // signature) where it differs from its default.
  bool optional_law = false;

  std::string section() const { return name.substr(0, name.find('.')); }
  std::string key() const { return name.substr(name.find('.') + 1); }
};

// The table, in the order the README lists the keys.
const std::vector<ConfigKey>& config_keys();
// The key of that name (std::out_of_range if none).
const ConfigKey& config_key(std::string_view name);

// " section.key=value" for every optional law's key (ConfigKey::optional_law) whose value
// in c differs from its default: the part of a trajectory's signature the optional laws make
// (empty for the paper's model, so older signatures stay valid).
std::string optional_law_signature(const Config& c);

// The README's key table (a Markdown table, header included): every key, its default as
// the resolved TOML of the defaults writes it (— where the key is optional) and its meaning.
std::string markdown_key_table();

}  // namespace rheodem
