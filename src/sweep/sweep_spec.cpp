#include "sweep/sweep_spec.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <sstream>
#include <toml++/toml.h>

#include "config/config.hpp"

namespace rheodem {

namespace {
namespace fs = std::filesystem;

// Values per grid axis, and runs per sweep, that a sweep file may ask for.
constexpr long kMaxAxisValues = 100000;
constexpr double kMaxRuns = 1e6;

std::string where(const std::string& file, const toml::source_region& r) {
  return file + ":" + std::to_string(r.begin.line);
}

std::string number_literal(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  std::string s = buf;
  // Keep it a TOML float ("1" would read back as an integer).
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
  return s;
}

// TOML literal of a scalar node, or empty if it is not a scalar.
std::string literal(const toml::node& n) {
  if (auto v = n.as_floating_point()) return number_literal(v->get());
  if (auto v = n.as_integer()) return std::to_string(v->get());
  if (auto v = n.as_boolean()) return v->get() ? "true" : "false";
  if (auto v = n.as_string()) return toml_string(v->get());
  return {};
}

// A [fixed] value may also be an array of scalars (run.window = [1.0, 3.0]).
std::string fixed_literal(const toml::node& n) {
  const toml::array* a = n.as_array();
  if (!a) return literal(n);
  std::string out = "[";
  for (std::size_t k = 0; k < a->size(); ++k) {
    const std::string item = literal(*a->get(k));
    if (item.empty()) return {};
    out += (k ? ", " : "") + item;
  }
  return out + "]";
}

// Inclusive range {from, to, step}; integers when from and step are integers.
std::vector<std::string> range_values(const toml::table& t, const std::string& at,
                                      const std::string& key, std::vector<std::string>& errors) {
  std::vector<std::string> out;
  for (const auto& [k, _] : t)
    if (k.str() != "from" && k.str() != "to" && k.str() != "step")
      errors.push_back(at + ": grid." + key + ": unknown range field '" + std::string(k.str()) +
                       "' (expected from, to and optionally step)");
  const toml::node* from = t.get("from");
  const toml::node* to = t.get("to");
  const toml::node* step = t.get("step");
  if (!from || !to || !from->is_number() || !to->is_number() || (step && !step->is_number())) {
    errors.push_back(at + ": grid." + key +
                     ": a range needs numbers 'from' and 'to' (and optionally 'step')");
    return out;
  }
  const bool integers = from->is_integer() && to->is_integer() && (!step || step->is_integer());
  if (integers) {
    const long long a = from->as_integer()->get(), b = to->as_integer()->get();
    const long long s = step ? step->as_integer()->get() : 1;
    if (s <= 0 || b < a) {
      errors.push_back(at + ": grid." + key + ": expected from <= to and a positive step");
      return out;
    }
    if ((b - a) / s >= kMaxAxisValues) {
      errors.push_back(at + ": grid." + key + ": the range has more than " + std::to_string(kMaxAxisValues) +
                       " values");
      return out;
    }
    for (long long v = a; v <= b; v += s) out.push_back(std::to_string(v));
    return out;
  }
  const double a = from->value<double>().value(), b = to->value<double>().value();
  const double s = step ? step->value<double>().value() : 1.0;
  if (!(s > 0.0) || b < a) {
    errors.push_back(at + ": grid." + key + ": expected from <= to and a positive step");
    return out;
  }
  const double span = std::floor((b - a) / s + 1e-9) + 1.0;
  if (!(span <= double(kMaxAxisValues))) {
    errors.push_back(at + ": grid." + key + ": the range has more than " + std::to_string(kMaxAxisValues) +
                     " values");
    return out;
  }
  const long count = long(span);
  if (count > kMaxAxisValues) {
    errors.push_back(at + ": grid." + key + ": the range has " + std::to_string(count) + " values");
    return out;
  }
  // a + k s, not repeated addition, so 0.1 steps do not drift.
  for (long k = 0; k < count; ++k) out.push_back(number_literal(a + double(k) * s));
  return out;
}

// A table of "section.key" = value overrides (a [fixed] table, or a part's fixed).
void read_fixed(const toml::node& node, const std::string& at, const std::string& part, const std::string& path,
                std::vector<std::string>& fixed, std::vector<std::string>& errors) {
  const toml::table* f = node.as_table();
  if (!f) {
    errors.push_back(at + ": " + part + "fixed must be a table of \"section.key\" = value");
    return;
  }
  for (const auto& [fk, fv] : *f) {
    const std::string lit = fixed_literal(fv);
    if (lit.empty())
      errors.push_back(where(path, fk.source()) + ": " + part + "fixed." + std::string(fk.str()) +
                       ": expected a number, string, boolean or an array of them");
    else fixed.push_back(std::string(fk.str()) + "=" + lit);
  }
}

// A table of axes, "section.key" = [values] or {from, to, step} (a [grid] or a part's grid),
// in file order.
void read_grid(const toml::node& node, const std::string& at, const std::string& part, const std::string& path,
               std::vector<SweepAxis>& out, std::vector<std::string>& errors) {
  const toml::table* g = node.as_table();
  if (!g) {
    errors.push_back(at + ": " + part + "grid must be a table of \"section.key\" = [values] or {from, to, step}");
    return;
  }
  std::vector<std::pair<std::pair<int, int>, SweepAxis>> axes;
  for (const auto& [gk, gv] : *g) {
    SweepAxis a;
    a.key = std::string(gk.str());
    const std::string gat = where(path, gk.source()) + (part.empty() ? "" : ": " + part.substr(0, part.size() - 2));
    if (const toml::array* arr = gv.as_array()) {
      for (const auto& e : *arr) {
        const std::string lit = literal(e);
        if (lit.empty()) errors.push_back(gat + ": grid." + a.key + ": values must be numbers, strings or booleans");
        else a.values.push_back(lit);
      }
    } else if (const toml::table* r = gv.as_table()) {
      a.values = range_values(*r, gat, a.key, errors);
    } else {
      const std::string lit = literal(gv);
      if (lit.empty()) errors.push_back(gat + ": grid." + a.key + ": expected a list or a range");
      else a.values.push_back(lit);
    }
    if (a.values.empty()) errors.push_back(gat + ": grid." + a.key + ": no values");
    for (const auto& v : a.values) a.tokens.push_back(axis_token(a.key, v));
    std::vector<std::string> sorted = a.values;
    std::sort(sorted.begin(), sorted.end());
    if (std::adjacent_find(sorted.begin(), sorted.end()) != sorted.end())
      errors.push_back(gat + ": grid." + a.key + ": a value is listed twice");
    axes.push_back({{int(gk.source().begin.line), int(gk.source().begin.column)}, std::move(a)});
  }
  // File order (toml++ iterates a table by key): by line, then column (an inline table).
  std::stable_sort(axes.begin(), axes.end(), [](const auto& x, const auto& y) { return x.first < y.first; });
  for (auto& [line, a] : axes) out.push_back(std::move(a));
}
}  // namespace

std::string axis_token(const std::string& key, const std::string& literal) {
  std::string value = literal;
  const bool is_string = !value.empty() && value.front() == '"';
  if (is_string) value = value.substr(1, value.size() - 2);
  if (!is_string && value != "true" && value != "false") {
    // Shortest decimal that reads back the same double (0.55 rather than 0.55000000000000004).
    // Fixed notation for ordinary magnitudes (50000, 0.0005), else the shortest %g
    // without its '+' (1e-12, 1e20).
    char buf[64];
    const double v = std::strtod(value.c_str(), nullptr);
    const bool fixed = std::abs(v) >= 1e-4 && std::abs(v) < 1e15;
    for (int digits = fixed ? 0 : 1; digits <= 17; ++digits) {
      std::snprintf(buf, sizeof buf, fixed ? "%.*f" : "%.*g", digits, v);
      if (std::strtod(buf, nullptr) == v) break;
    }
    value = buf;
    value.erase(std::remove(value.begin(), value.end(), '+'), value.end());
  }
  std::string token;
  if (!is_string) {
    const auto dot = key.rfind('.');
    token = dot == std::string::npos ? key : key.substr(dot + 1);
  }
  token += value;
  for (char& c : token)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '-' || c == '_')) c = '-';
  // Never ".", "..", a hidden name or an empty one: a run's directory stays inside the sweep's.
  for (char& c : token) {
    if (c != '.') break;
    c = '-';
  }
  if (token.empty()) token = "-";
  return token;
}

SweepSpec load_sweep(const std::string& path) {
  SweepSpec s;
  s.source = path;
  toml::table t;
  try {
    t = toml::parse_file(path);
  } catch (const toml::parse_error& e) {
    std::ostringstream m;
    m << path << ":" << e.source().begin.line << ": " << e.description();
    throw ConfigError({m.str()});
  } catch (const std::exception& e) {
    throw ConfigError({path + ": cannot read the sweep file (" + e.what() + ")"});
  }
  const fs::path dir = fs::path(path).parent_path();
  auto resolve = [&](const std::string& p) { return (fs::path(p).is_absolute() ? fs::path(p) : dir / p).lexically_normal().string(); };
  std::vector<std::string> errors;
  for (const auto& [k, node] : t) {
    const std::string key(k.str());
    const std::string at = where(path, k.source());
    if (key == "base") {
      if (auto v = node.value<std::string>()) s.base = resolve(*v);
      else errors.push_back(at + ": base: expected the path of a configuration file (a string)");
    } else if (key == "output") {
      if (auto v = node.value<std::string>()) s.output = resolve(*v);
      else errors.push_back(at + ": output: expected a directory (a string)");
    } else if (key == "workers" || key == "threads_per_run") {
      auto v = node.as_integer();
      if (!v || v->get() < 1 || v->get() > 4096)
        errors.push_back(at + ": " + key + ": expected an integer from 1 to 4096");
      else (key == "workers" ? s.workers : s.threads_per_run) = int(v->get());
    } else if (key == "chain_biaxial") {
      if (auto v = node.value<bool>()) s.chain_biaxial = *v;
      else errors.push_back(at + ": chain_biaxial: expected true or false");
    } else if (key == "fixed") {
      read_fixed(node, at, "", path, s.fixed, errors);
    } else if (key == "grid") {
      read_grid(node, at, "", path, s.axes, errors);
    } else if (key == "part") {
      const toml::array* parts = node.as_array();
      if (!parts || !parts->is_array_of_tables()) {
        errors.push_back(at + ": part: expected [[part]] tables, each with a grid and optionally fixed values");
        continue;
      }
      for (std::size_t n = 0; n < parts->size(); ++n) {
        const toml::table& pt = *parts->get(n)->as_table();
        const std::string name = "part " + std::to_string(n + 1) + ": ";
        SweepPart part;
        for (const auto& [pk, pv] : pt) {
          const std::string pat = where(path, pk.source());
          if (pk.str() == "fixed") read_fixed(pv, pat, name, path, part.fixed, errors);
          else if (pk.str() == "grid") read_grid(pv, pat, name, path, part.axes, errors);
          else
            errors.push_back(pat + ": " + name + "unknown key '" + std::string(pk.str()) + "'; known: fixed, grid");
        }
        if (part.axes.empty())
          errors.push_back(where(path, pt.source()) + ": " + name + "the part needs a grid");
        s.parts.push_back(std::move(part));
      }
    } else {
      errors.push_back(at + ": unknown key '" + key +
                       "'; known: base, output, workers, threads_per_run, chain_biaxial, [fixed], [grid], [[part]]");
    }
  }
  if (s.output.empty()) errors.push_back(path + ": output: the sweep needs an output directory");
  if (!s.parts.empty() && !s.axes.empty())
    errors.push_back(path + ": [grid] and [[part]]: a sweep has one grid or parts, not both");
  if (!s.parts.empty()) {
    s.axes = s.parts.front().axes;
    auto keys = [](const std::vector<SweepAxis>& axes) {
      std::vector<std::string> k;
      for (const auto& a : axes) k.push_back(a.key);
      std::sort(k.begin(), k.end());
      return k;
    };
    for (std::size_t k = 1; k < s.parts.size(); ++k)
      if (!s.parts[k].axes.empty() && keys(s.parts[k].axes) != keys(s.axes))
        errors.push_back(path + ": part " + std::to_string(k + 1) +
                         ": every part must list the same grid keys as the first (one results column per key)");
  }
  if (s.axes.empty() && s.parts.empty()) errors.push_back(path + ": [grid]: the sweep needs at least one axis");
  std::vector<const std::vector<SweepAxis>*> grids;
  if (s.parts.empty()) grids.push_back(&s.axes);
  for (const auto& part : s.parts) grids.push_back(&part.axes);
  double runs_asked = 0.0;
  for (const auto* g : grids) {
    double product = 1.0;
    for (const auto& a : *g) {
      product *= double(a.values.size());
      if (a.key == "output.dir")
        errors.push_back(path + ": grid.output.dir: run directories are named by the sweep");
    }
    runs_asked += product;
  }
  if (runs_asked > kMaxRuns)
    errors.push_back(path + ": the grid has " + std::to_string(long(runs_asked)) + " runs, more than " +
                     std::to_string(long(kMaxRuns)));
  // Every run's configuration must load: check the first and the last point now, so a
  // typo in a key fails before any run starts (each run is checked again when it runs).
  if (errors.empty()) {
    const std::vector<SweepRun> runs = expand_sweep(s);
    std::vector<std::string> names;
    for (const SweepRun& r : runs) names.push_back(r.name);
    std::sort(names.begin(), names.end());
    const auto dup = std::adjacent_find(names.begin(), names.end());
    if (dup != names.end())
      errors.push_back(path + ": two runs would share the directory name " + *dup);
    for (std::size_t k = 0; k < runs.size(); ++k) {
      const SweepRun& r = runs[k];
      // The first and last run of every part.
      if (k != 0 && k + 1 != runs.size() && runs[k - 1].part == r.part && runs[k + 1].part == r.part) continue;
      try {
        load_config(s.base, r.overrides);
      } catch (const ConfigError& e) {
        for (const auto& m : e.messages()) errors.push_back(path + ": run " + r.name + ": " + m);
      }
    }
  }
  if (!errors.empty()) throw ConfigError(errors);
  return s;
}

std::vector<SweepRun> expand_sweep(const SweepSpec& spec) {
  std::vector<SweepRun> runs;
  std::vector<SweepPart> parts = spec.parts;
  if (parts.empty()) parts.push_back({{}, spec.axes});
  std::map<std::string, int> by_name;
  for (std::size_t p = 0; p < parts.size(); ++p) {
    const std::vector<SweepAxis>& axes = parts[p].axes;
    std::size_t total = 1;
    for (const auto& a : axes) total *= a.values.size();
    for (std::size_t k = 0; k < total; ++k) {
      SweepRun r;
      r.index = int(runs.size());
      r.part = int(p);
      r.overrides = spec.fixed;
      r.overrides.insert(r.overrides.end(), parts[p].fixed.begin(), parts[p].fixed.end());
      std::size_t rest = k;
      std::vector<std::size_t> choice(axes.size());
      for (std::size_t ax = axes.size(); ax-- > 0;) {
        choice[ax] = rest % axes[ax].values.size();
        rest /= axes[ax].values.size();
      }
      for (std::size_t ax = 0; ax < axes.size(); ++ax) {
        const SweepAxis& a = axes[ax];
        const std::string& v = a.values[choice[ax]];
        r.overrides.push_back(a.key + "=" + v);
        r.point.push_back({a.key, v});
        r.name += (r.name.empty() ? "" : "_") + a.tokens[choice[ax]];
        if (a.key == "flow.type") r.flow = v.substr(1, v.size() - 2);
      }
      runs.push_back(std::move(r));
    }
  }
  for (auto& r : runs) by_name[r.name] = r.index;
  for (auto& r : runs) r.group = r.index;
  if (spec.chain_biaxial) {
    for (auto& r : runs) {
      if (r.flow != "biaxial") continue;
      // The same point with flow.type = "uniaxial".
      std::string name;
      for (std::size_t ax = 0; ax < r.point.size(); ++ax) {
        const auto& [key, v] = r.point[ax];
        name += (name.empty() ? "" : "_") + axis_token(key, key == "flow.type" ? "\"uniaxial\"" : v);
      }
      const auto it = by_name.find(name);
      if (it != by_name.end()) {
        r.depends_on = it->second;
        r.group = runs[it->second].group;
      }
    }
  }
  return runs;
}

}  // namespace rheodem
