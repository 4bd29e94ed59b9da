#include "config/config.hpp"

#include "config/config_keys.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <cstdlib>
#include <cstdio>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <type_traits>
#include <variant>
#include <toml++/toml.h>

#include "box/boundaries.hpp"
#include "observables/flow_observables.hpp"

namespace rheodem {

namespace {


std::string quote(const toml::node& n) {
  std::ostringstream s;
  if (auto str = n.as_string()) s << toml_string(str->get());
  else if (auto f = n.as_floating_point()) s << exact_number(f->get());
  else if (auto i = n.as_integer()) s << i->get();
  else if (auto b = n.as_boolean()) s << (b->get() ? "true" : "false");
  else if (n.is_array()) s << toml::json_formatter{*n.as_array()};
  else s << "(a " << n.type() << ")";
  return s.str();
}

std::string type_name(const toml::node& n) {
  switch (n.type()) {
    case toml::node_type::string: return "a string";
    case toml::node_type::integer: return "an integer";
    case toml::node_type::floating_point: return "a number";
    case toml::node_type::boolean: return "a boolean";
    case toml::node_type::array: return "an array";
    case toml::node_type::table: return "a table";
    default: return "a date/time";
  }
}

// A 3x3 array of finite numbers [[row 0], [row 1], [row 2]]; false (out partly set) otherwise.
bool read_matrix(const toml::node& n, Mat3& out) {
  const toml::array* rows = n.as_array();
  bool ok = rows && rows->size() == 3;
  for (std::size_t i = 0; ok && i < 3; ++i) {
    const toml::array* row = (*rows)[i].as_array();
    ok = row && row->size() == 3;
    for (std::size_t j = 0; ok && j < 3; ++j) {
      const auto v = (*row)[j].value<double>();
      ok = v && std::isfinite(*v);
      if (ok) out(int(i), int(j)) = *v;
    }
  }
  return ok;
}

double largest_entry(const Mat3& g) {
  double scale = 0.0;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) scale = std::max(scale, std::abs(g(i, j)));
  return scale;
}

std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> prev(b.size() + 1), cur(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j)
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1,
                         prev[j - 1] + (std::tolower(a[i - 1]) == std::tolower(b[j - 1]) ? 0 : 1)});
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

struct Override {
  toml::table holder;  // holds the parsed value under key "v"
  std::string origin;  // "--set key=value"
};

class Reader {
 public:
  Reader(toml::table file, std::string name, std::map<std::string, Override> overrides)
      : file_(std::move(file)), name_(std::move(name)), overrides_(std::move(overrides)) {}

  // A value node with its origin, or nothing when the key is absent.
  std::optional<std::pair<const toml::node*, std::string>> find(const std::string& section,
                                                                const std::string& key) {
    const std::string full = section + "." + key;
    known_[section].insert(key);
    if (auto it = overrides_.find(full); it != overrides_.end())
      return std::make_pair(it->second.holder.get("v"), it->second.origin);
    const toml::node* sec = file_.get(section);
    if (!sec || !sec->is_table()) return std::nullopt;
    const toml::node* n = sec->as_table()->get(key);
    if (!n) return std::nullopt;
    return std::make_pair(n, name_ + ":" + std::to_string(n->source().begin.line));
  }

  void error(const std::string& origin, const std::string& full, const toml::node& n,
             const std::string& expected) {
    errors_.push_back(origin + ": " + full + " = " + quote(n) + ": expected " + expected);
  }
  void error(const std::string& message) { errors_.push_back(message); }

  // A real number in [lo, hi] (open ends where lo_open / hi_open).
  void number(const std::string& section, const std::string& key, double& out, double lo,
              double hi, bool lo_open, bool hi_open, const std::string& meaning) {
    auto f = find(section, key);
    if (!f) return;
    const toml::node& n = *f->first;
    const std::string full = section + "." + key;
    std::ostringstream range;
    range << meaning << " in " << (lo_open ? "(" : "[") << lo << ", "
          << (hi == std::numeric_limits<double>::infinity() ? std::string("inf")
                                                             : std::to_string(hi).substr(0, 8))
          << (hi_open ? ")" : "]");
    if (!n.is_number()) {
      error(f->second, full, n, range.str() + ", got " + type_name(n));
      return;
    }
    const double v = n.value<double>().value();
    const bool ok = std::isfinite(v) && (lo_open ? v > lo : v >= lo) && (hi_open ? v < hi : v <= hi);
    if (!ok) {
      error(f->second, full, n, range.str());
      return;
    }
    out = v;
  }

  void positive(const std::string& section, const std::string& key, double& out,
                const std::string& meaning) {
    number(section, key, out, 0.0, std::numeric_limits<double>::infinity(), true, true, meaning);
  }

  void non_negative(const std::string& section, const std::string& key, double& out,
                    const std::string& meaning) {
    number(section, key, out, 0.0, std::numeric_limits<double>::infinity(), false, true, meaning);
  }

  template <class Int>
  void integer(const std::string& section, const std::string& key, Int& out, long long lo,
               long long hi, const std::string& meaning) {
    auto f = find(section, key);
    if (!f) return;
    const toml::node& n = *f->first;
    const std::string full = section + "." + key;
    const std::string expected = meaning + " (an integer in [" + std::to_string(lo) + ", " +
                                 std::to_string(hi) + "])";
    if (!n.is_integer()) {
      error(f->second, full, n, expected + ", got " + type_name(n));
      return;
    }
    const long long v = n.as_integer()->get();
    if (v < lo || v > hi) {
      error(f->second, full, n, expected);
      return;
    }
    out = Int(v);
  }

  void boolean(const std::string& section, const std::string& key, bool& out) {
    auto f = find(section, key);
    if (!f) return;
    const toml::node& n = *f->first;
    if (!n.is_boolean()) {
      error(f->second, section + "." + key, n, "true or false, got " + type_name(n));
      return;
    }
    out = n.as_boolean()->get();
  }

  void string(const std::string& section, const std::string& key, std::string& out,
              const std::vector<std::string>& choices = {}) {
    auto f = find(section, key);
    if (!f) return;
    const toml::node& n = *f->first;
    std::string expected = "a string";
    if (!choices.empty()) {
      expected = "one of";
      for (const auto& c : choices) expected += " \"" + c + "\"";
    }
    if (!n.is_string()) {
      error(f->second, section + "." + key, n, expected + ", got " + type_name(n));
      return;
    }
    const std::string v = n.as_string()->get();
    if (!choices.empty() && std::find(choices.begin(), choices.end(), v) == choices.end()) {
      error(f->second, section + "." + key, n, expected);
      return;
    }
    out = v;
  }

  bool present(const std::string& section, const std::string& key) {
    return find(section, key).has_value();
  }

  // Every key asked for so far, by section.
  const std::map<std::string, std::set<std::string>>& known() const { return known_; }

  // Reports every key that no reader asked for.
  void check_unknown() {
    auto suggest = [&](const std::string& section, const std::string& key) {
      std::string best;
      std::size_t best_d = 3;
      for (const auto& k : known_[section]) {
        const std::size_t d = edit_distance(k, key);
        if (d < best_d) {
          best_d = d;
          best = k;
        }
      }
      std::string known;
      for (const auto& k : known_[section]) known += (known.empty() ? "" : ", ") + k;
      return (best.empty() ? std::string() : " (did you mean '" + section + "." + best + "'?)") +
             "; known keys in [" + section + "]: " + known;
    };
    for (auto&& [k, v] : file_) {
      const std::string section(k.str());
      if (claimed_.count(section)) continue;
      if (!known_.count(section)) {
        std::string sections;
        for (const auto& [s, _] : known_) sections += (sections.empty() ? "" : ", ") + s;
        errors_.push_back(name_ + ":" + std::to_string(v.source().begin.line) +
                          ": unknown section [" + section + "]; known sections: " + sections);
        continue;
      }
      if (!v.is_table()) {
        errors_.push_back(name_ + ":" + std::to_string(v.source().begin.line) + ": '" + section +
                          "' must be a [section] table, got " + type_name(v));
        continue;
      }
      for (auto&& [kk, vv] : *v.as_table()) {
        const std::string key(kk.str());
        if (!known_[section].count(key))
          errors_.push_back(name_ + ":" + std::to_string(vv.source().begin.line) +
                            ": unknown key '" + section + "." + key + "'" + suggest(section, key));
      }
    }
    for (const auto& [full, o] : overrides_) {
      const auto dot = full.find('.');
      const std::string section = full.substr(0, dot);
      const std::string key = dot == std::string::npos ? "" : full.substr(dot + 1);
      if (!known_.count(section) || !known_[section].count(key))
        errors_.push_back(o.origin + ": unknown key '" + full + "'" +
                          (known_.count(section) ? suggest(section, key) : std::string()));
    }
  }

  const std::vector<std::string>& errors() const { return errors_; }
  std::vector<std::string>& errors() { return errors_; }
  const toml::table& file() const { return file_; }
  const std::string& name() const { return name_; }
  // An array of tables read by its own parser (check_unknown leaves it alone).
  void claim_array(const std::string& key) { claimed_.insert(key); }

 private:
  toml::table file_;
  std::string name_;
  std::map<std::string, Override> overrides_;
  std::map<std::string, std::set<std::string>> known_;
  std::set<std::string> claimed_;
  std::vector<std::string> errors_;
};

std::map<std::string, Override> parse_overrides(const std::vector<std::string>& args,
                                                std::vector<std::string>& errors) {
  std::map<std::string, Override> out;
  for (const auto& arg : args) {
    const std::string origin = "--set " + arg;
    const auto eq = arg.find('=');
    if (eq == std::string::npos || eq == 0) {
      errors.push_back(origin + ": expected section.key=value");
      continue;
    }
    std::string key = arg.substr(0, eq);
    const std::string value = arg.substr(eq + 1);
    if (key.find('.') == std::string::npos) {
      errors.push_back(origin + ": expected section.key=value (the key needs its section)");
      continue;
    }
    Override o;
    o.origin = origin;
    try {
      o.holder = toml::parse("v = " + value);
    } catch (const toml::parse_error&) {
      // Not a TOML value: take it as a bare string (e.g. flow.type=shear).
      o.holder = toml::table{{"v", value}};
    }
    out[key] = std::move(o);
  }
  return out;
}

// [[protocol]]: an array of segment tables, each checked field by field with its line.
void read_protocol(Reader& r, Config& c) {
  r.claim_array("protocol");
  const toml::node* node = r.file().get("protocol");
  if (!node) return;
  const std::string at0 = r.name() + ":" + std::to_string(node->source().begin.line);
  const toml::array* segments = node->as_array();
  if (!segments || segments->empty() || !segments->is_array_of_tables()) {
    r.error(at0 + ": protocol must be one or more [[protocol]] tables");
    return;
  }
  const std::vector<std::string> flows = {"shear", "planar", "uniaxial", "biaxial", "general"};
  const std::set<std::string> keys = {"flow", "gradient", "rate", "strain", "boundaries", "amplitude",
                                      "frequency", "cycles"};
  for (std::size_t k = 0; k < segments->size(); ++k) {
    const toml::table& t = *segments->get(k)->as_table();
    Config::Segment seg;
    const std::string at = r.name() + ":" + std::to_string(t.source().begin.line);
    const std::string label = "protocol segment " + std::to_string(k + 1);
    seg.origin = at;
    for (auto&& [key, value] : t)
      if (!keys.count(std::string(key.str())))
        r.error(r.name() + ":" + std::to_string(value.source().begin.line) + ": " + label + ": unknown key '" +
                std::string(key.str()) + "' (known: flow, rate, strain, boundaries, gradient, amplitude, "
                "frequency, cycles)");
    auto line_of = [&](const char* key) {
      return r.name() + ":" + std::to_string(t.get(key)->source().begin.line);
    };
    auto positive = [&](const char* key, double& out, const char* meaning) {
      const toml::node* n = t.get(key);
      if (!n) return false;
      const auto v = n->value<double>();
      if (!n->is_number() || !v || !std::isfinite(*v) || !(*v > 0.0)) {
        r.error(line_of(key) + ": " + label + ": " + key + " = " + quote(*n) + ": expected " + meaning +
                " (a positive number)");
        return false;
      }
      out = *v;
      return true;
    };
    if (const toml::node* f = t.get("flow"); !f) {
      r.error(at + ": " + label + " needs flow (one of \"shear\" \"planar\" \"uniaxial\" \"biaxial\" \"general\")");
    } else if (!f->is_string() || std::find(flows.begin(), flows.end(), f->as_string()->get()) == flows.end()) {
      r.error(line_of("flow") + ": " + label + ": flow = " + quote(*f) +
              ": expected one of \"shear\" \"planar\" \"uniaxial\" \"biaxial\" \"general\"");
    } else {
      seg.flow = f->as_string()->get();
    }
    if (const toml::node* g = t.get("gradient")) {
      const bool ok = read_matrix(*g, seg.gradient);
      const double scale = largest_entry(seg.gradient);
      if (!ok || scale == 0.0 || std::abs(trace(seg.gradient)) > 1e-12 * scale)
        r.error(line_of("gradient") + ": " + label + ": gradient: expected a non-zero traceless 3x3 array");
      else if (seg.flow != "general")
        r.error(line_of("gradient") + ": " + label + ": gradient is only read for flow = \"general\"");
    } else if (seg.flow == "general") {
      r.error(at + ": " + label + ": flow = \"general\" needs gradient, a traceless 3x3 array per unit rate");
    }
    if (const toml::node* b = t.get("boundaries")) {
      if (!b->is_string()) r.error(line_of("boundaries") + ": " + label + ": boundaries: expected a string");
      else seg.boundaries = b->as_string()->get();
    }
    seg.oscillatory = t.contains("amplitude") || t.contains("frequency") || t.contains("cycles");
    if (seg.oscillatory) {
      const bool a = positive("amplitude", seg.amplitude, "the strain amplitude gamma0");
      const bool w = positive("frequency", seg.frequency, "the angular frequency omega (per unit time)");
      const bool n = positive("cycles", seg.cycles, "the number of periods");
      for (const char* key : {"amplitude", "frequency", "cycles"})
        if (!t.contains(key)) r.error(at + ": " + label + ": an oscillatory segment needs " + key);
      for (const char* key : {"rate", "strain"})
        if (t.contains(key))
          r.error(line_of(key) + ": " + label + ": " + key + " is not read for an oscillatory segment (its peak "
                  "rate is amplitude x frequency, its length 2 pi x cycles x amplitude of strain)");
      if (a && w && n) {
        seg.rate = seg.amplitude * seg.frequency;
        seg.strain = 2.0 * kPi * seg.cycles * seg.amplitude;
      }
    } else {
      if (!t.contains("strain")) r.error(at + ": " + label + " needs strain (or amplitude, frequency and cycles)");
      positive("strain", seg.strain, "the segment's strain");
      seg.rate = c.flow.rate;
      positive("rate", seg.rate, "the segment's rate g");
    }
    if (!seg.flow.empty()) {
      const FlowKind kind = *flow_kind(seg.flow);
      const Mat3 g = kind == FlowKind::general ? seg.gradient : preset_gradient(kind);
      try {
        resolve_boundaries(seg.boundaries, kind == FlowKind::shear, g);
      } catch (const std::invalid_argument& e) {
        r.error(at + ": " + label + ": boundaries = \"" + seg.boundaries + "\" does not fit flow = \"" + seg.flow +
                "\": " + e.what());
      }
    }
    c.protocol.push_back(seg);
  }
  // The run's strain and first flow follow from the protocol; explicit values must agree.
  double total = 0.0;
  for (const auto& seg : c.protocol) total += seg.strain;
  if (auto f = r.find("run", "strain"); f && std::abs(c.run.strain - total) > 1e-9 * total)
    r.error(f->second + ": run.strain = " + exact_number(c.run.strain) +
            " disagrees with the protocol's total strain " + exact_number(total) + " (leave run.strain out)");
  c.run.strain = total;
  if (auto f = r.find("flow", "type"); f && c.flow.type != c.protocol.front().flow)
    r.error(f->second + ": flow.type = \"" + c.flow.type + "\" disagrees with the first protocol segment's flow \"" +
            c.protocol.front().flow + "\" (leave flow.type out)");
  if (!c.protocol.front().flow.empty()) c.flow.type = c.protocol.front().flow;
  if (c.flow.type == "general") c.flow.gradient = c.protocol.front().gradient;
  if (auto f = r.find("flow", "boundaries"))
    r.error(f->second + ": with a protocol each segment names its boundaries (protocol.boundaries)");
  // Kraynik-Reinelt segments need their lattice from the start: one family, diagonal flows before.
  std::string family;
  bool non_diagonal_before = false;
  for (std::size_t k = 0; k < c.protocol.size(); ++k) {
    const auto& seg = c.protocol[k];
    const bool kr = seg.boundaries == "kraynik-reinelt" || seg.boundaries == "generalised-kraynik-reinelt";
    if (kr) {
      if (!family.empty() && family != seg.boundaries)
        r.error(seg.origin + ": protocol segment " + std::to_string(k + 1) + ": \"" + seg.boundaries +
                "\" and \"" + family + "\" cells are different lattices; use one family in a protocol");
      family = seg.boundaries;
      if (non_diagonal_before)
        r.error(seg.origin + ": protocol segment " + std::to_string(k + 1) +
                ": Kraynik-Reinelt boundaries after a shear (non-diagonal) segment: the sheared cell is no "
                "longer a Kraynik-Reinelt lattice");
    }
    if (seg.flow == "shear") non_diagonal_before = true;
    if (seg.flow == "general") {
      const Mat3& g = seg.gradient;
      if (g(0, 1) != 0 || g(0, 2) != 0 || g(1, 0) != 0 || g(1, 2) != 0 || g(2, 0) != 0 || g(2, 1) != 0)
        non_diagonal_before = true;
    }
  }
  if (!family.empty() && c.system.box != "auto")
    r.error(c.protocol.front().origin + ": a protocol with \"" + family +
            "\" boundaries fixes the starting cell; system.box must be \"auto\"");
}

// Reads and checks key `name` of the table (config_keys.hpp) into its field of c.
void read_key(Reader& r, Config& c, const std::string& name) {
  const ConfigKey& k = config_key(name);
  const std::string section = k.section(), key = k.key();
  switch (k.kind) {
    case ConfigKey::Kind::real:
      r.number(section, key, std::get<double& (*)(Config&)>(k.field)(c), k.lo, k.hi, k.lo_open, k.hi_open,
               k.expected);
      return;
    case ConfigKey::Kind::integer:
      if (auto* f = std::get_if<int& (*)(Config&)>(&k.field)) r.integer(section, key, (*f)(c), k.int_lo, k.int_hi, k.expected);
      else r.integer(section, key, std::get<std::uint64_t& (*)(Config&)>(k.field)(c), k.int_lo, k.int_hi, k.expected);
      return;
    case ConfigKey::Kind::boolean: r.boolean(section, key, std::get<bool& (*)(Config&)>(k.field)(c)); return;
    case ConfigKey::Kind::text: r.string(section, key, std::get<std::string& (*)(Config&)>(k.field)(c)); return;
    case ConfigKey::Kind::choice:
      r.string(section, key, std::get<std::string& (*)(Config&)>(k.field)(c), k.choices);
      return;
    case ConfigKey::Kind::special: break;
  }
  throw std::logic_error("read_key: " + name + " is read by its own code");
}

Config read(Reader& r, const std::string& name) {
  Config c;
  c.source = name;
  // Every key of the table first (config_keys.hpp), then the special ones and the checks
  // that relate keys.
  for (const ConfigKey& k : config_keys())
    if (k.kind != ConfigKey::Kind::special) read_key(r, c, k.name);

  if (c.system.N % 2 != 0)
    r.error("system.N = " + std::to_string(c.system.N) +
            ": expected an even number (small and large spheres come in equal numbers)");
  if (auto f = r.find("system", "box")) {
    const toml::node& n = *f->first;
    if (n.is_string()) {
      const std::string v = n.as_string()->get();
      if (v == "auto" || v == "cube" || v == "window_cube") c.system.box = v;
      else r.error(f->second, "system.box", n, "\"auto\", \"cube\", \"window_cube\" or [lx, ly, lz]");
    } else if (const toml::array* a = n.as_array(); a && a->size() == 3) {
      bool ok = true;
      for (int k = 0; k < 3; ++k) {
        const auto v = (*a)[std::size_t(k)].value<double>();
        if (!v || !(*v > 0.0) || !std::isfinite(*v)) ok = false;
        else c.system.box_aspect[k] = *v;
      }
      if (ok) c.system.box = "aspect";
      else r.error(f->second, "system.box", n, "three positive relative lengths [lx, ly, lz]");
    } else {
      r.error(f->second, "system.box", n, "\"auto\", \"cube\", \"window_cube\" or [lx, ly, lz]");
    }
  }

  const auto grad = r.find("flow", "gradient");
  if (grad) {
    const toml::node& n = *grad->first;
    const bool ok = read_matrix(n, c.flow.gradient);
    if (!ok) {
      r.error(grad->second, "flow.gradient", n, "a 3x3 array of numbers [[dUx/dx, dUx/dy, dUx/dz], ...] per unit rate");
    } else if (c.flow.type != "general") {
      r.error(grad->second + ": flow.gradient is only read for flow.type = \"general\" (here \"" +
              c.flow.type + "\", whose gradient is fixed)");
    } else {
      const Mat3& g = c.flow.gradient;
      const double scale = largest_entry(g);
      const double tr = trace(g);
      if (scale == 0.0) {
        r.error(grad->second, "flow.gradient", n, "a non-zero gradient");
      } else if (std::abs(tr) > 1e-12 * scale) {
        std::ostringstream m;
        m << "a traceless gradient (trace " << tr << " would change the volume at rate " << tr
          << " g, which an incompressible suspension cannot do)";
        r.error(grad->second, "flow.gradient", n, m.str());
      }
    }
  } else if (c.flow.type == "general") {
    r.error(name + ": flow.type = \"general\" needs flow.gradient, a traceless 3x3 array per unit rate");
  }

  if (const auto b = r.find("flow", "boundaries"); b && flow_kind(c.flow.type)) {
    const FlowKind k = *flow_kind(c.flow.type);
    const Mat3 g = k == FlowKind::general ? c.flow.gradient : preset_gradient(k);
    try {
      const Boundaries resolved = resolve_boundaries(c.flow.boundaries, k == FlowKind::shear, g);
      if (required_cell_shape(resolved, g) && c.system.box != "auto")
        r.error(b->second + ": flow.boundaries = \"" + c.flow.boundaries +
                "\" fixes the starting cell (a rotated lattice); system.box must be \"auto\", not \"" +
                c.system.box + "\"");
    } catch (const std::invalid_argument& e) {
      r.error(b->second + ": flow.boundaries = \"" + c.flow.boundaries + "\" does not fit flow.type = \"" +
              c.flow.type + "\": " + e.what());
    }
  }

  // The fluid viscosity, or the Stokes number St = rho g a^2 / eta_f that fixes it.
  const bool has_eta = r.present("fluid", "eta_f");
  const bool has_st = r.present("fluid", "stokes");
  if (has_st) {
    double st = 0.0;
    r.positive("fluid", "stokes", st, "the Stokes number rho g a^2 / eta_f");
    if (has_eta) r.error(name + ": give fluid.eta_f or fluid.stokes, not both");
    else if (st > 0.0)
      c.fluid.eta_f = c.system.density * c.flow.rate * c.system.radius * c.system.radius / st;
  }

  const bool has_kn = r.present("contacts", "k_n");
  const bool has_hat = r.present("contacts", "rate_hat");
  if (has_hat) {
    double hat = 0.0;
    r.positive("contacts", "rate_hat", hat, "the stiffness-scaled rate 2 g a / sqrt(k_n/(2 rho a))");
    if (has_kn) r.error(name + ": give contacts.k_n or contacts.rate_hat, not both");
    else if (hat > 0.0) {
      const double s = 2.0 * c.flow.rate * c.system.radius / hat;
      c.contacts.k_n = 2.0 * c.system.density * c.system.radius * s * s;
    }
  }
  if (c.contacts.kr_over_kn > 0.0 && !(c.contacts.mu_roll > 0.0))
    r.error("contacts.mu_roll = " + exact_number(c.contacts.mu_roll) + ": expected a positive limit where "
            "contacts.kr_over_kn = " + exact_number(c.contacts.kr_over_kn) +
            " (rolling resistance on; with mu_roll = 0 it would resist nothing)");

  if (c.lubrication.h_min >= c.lubrication.h_cut)
    r.error("lubrication.h_min = " + exact_number(c.lubrication.h_min) +
            ": expected a gap below lubrication.h_cut = " + exact_number(c.lubrication.h_cut));

  if (c.repulsion.enabled && !(c.repulsion.f0 > 0.0))
    r.error("repulsion.F0 = " + exact_number(c.repulsion.f0) +
            ": expected a positive force at contact where repulsion.enabled = true");

  if (auto f = r.find("run", "dt")) {
    const toml::node& n = *f->first;
    if (n.is_string() && n.as_string()->get() == "auto") c.run.dt = 0.0;
    else if (n.is_number() && n.value<double>().value() > 0.0) c.run.dt = n.value<double>().value();
    else r.error(f->second, "run.dt", n, "\"auto\" or a positive time step");
  }
  if (auto f = r.find("run", "window")) {
    const toml::node& n = *f->first;
    const toml::array* a = n.as_array();
    if (!a || a->size() != 2 || !(*a)[0].is_number() || !(*a)[1].is_number() ||
        !((*a)[0].value<double>().value() >= 0.0) ||
        !((*a)[1].value<double>().value() > (*a)[0].value<double>().value())) {
      r.error(f->second, "run.window", n, "[start, end] strains with 0 <= start < end");
    } else {
      c.run.window_start = (*a)[0].value<double>().value();
      c.run.window_end = (*a)[1].value<double>().value();
    }
  }

  r.positive("flow", "stress", c.flow.stress, "the flow's scalar stress held by flow.control = \"stress\"");
  r.positive("flow", "pressure", c.flow.pressure, "the pressure held by flow.control = \"pressure\"");
  for (const char* key : {"stress", "pressure"}) {
    const auto f = r.find("flow", key);
    if (f && c.flow.control != key)
      r.error(f->second + ": flow." + key + " is only read with flow.control = \"" + key + "\" (here \"" +
              c.flow.control + "\")");
    if (!f && c.flow.control == key)
      r.error(name + ": flow.control = \"" + key + "\" needs flow." + key + ", the value to hold");
  }
  if (c.flow.control != "rate") {
    const auto f = r.find("flow", "control");
    const std::string at = f ? f->second : name;
    if (c.run.integrator != "overdamped")
      r.error(at + ": flow.control = \"" + c.flow.control +
              "\" needs run.integrator = \"overdamped\" (the rate is solved from the force balance)");
    if (r.file().get("protocol"))
      r.error(at + ": flow.control = \"" + c.flow.control + "\" runs one steady flow; it cannot follow a [[protocol]]");
    if (c.run.dt > 0.0)
      r.error(at + ": flow.control = \"" + c.flow.control +
              "\": the time step follows the solved rate (overdamped.strain_step per step); leave run.dt out");
  }

  if (c.overdamped.springs == "exact" && c.flow.control == "pressure") {
    const auto f = r.find("overdamped", "springs");
    r.error((f ? f->second : name) +
            ": overdamped.springs = \"exact\" holds the rate or the stress (flow.control = \"rate\" or "
            "\"stress\"), not yet the pressure: the pressure at a step's end falls with the trial rate there "
            "(README, \"Exact implicit springs\"). Use overdamped.springs = \"implicit\"");
  }

  // Unset: a directory of the configuration's own, so two configurations never share one.
  if (c.output.dir.empty())
    c.output.dir = name == "(defaults)" ? std::string("results/defaults")
                                        : "results/" + std::filesystem::path(name).stem().string();
  read_protocol(r, c);
  r.check_unknown();
  if (!r.errors().empty()) throw ConfigError(r.errors());
  return c;
}

}  // namespace

ConfigError::ConfigError(std::vector<std::string> messages)
    : std::runtime_error([&] {
        std::string s = "invalid configuration:";
        for (const auto& m : messages) s += "\n  " + m;
        return s;
      }()),
      messages_(std::move(messages)) {}

Config parse_config(const std::string& text, const std::string& name,
                    const std::vector<std::string>& overrides) {
  std::vector<std::string> errors;
  toml::table file;
  try {
    file = toml::parse(text, name);
  } catch (const toml::parse_error& e) {
    throw ConfigError({name + ":" + std::to_string(e.source().begin.line) + ": " +
                       std::string(e.description())});
  }
  auto ov = parse_overrides(overrides, errors);
  if (!errors.empty()) throw ConfigError(errors);
  Reader r(std::move(file), name, std::move(ov));
  return read(r, name);
}

std::vector<std::string> configuration_keys() {
  Reader r(toml::table{}, "defaults", {});
  read(r, "defaults");
  std::vector<std::string> keys;
  for (const auto& [section, names] : r.known())
    for (const std::string& key : names) keys.push_back(section + "." + key);
  return keys;
}

std::string exact_number(double v) {
  char buf[40];
  for (int digits = 1; digits <= 17; ++digits) {
    std::snprintf(buf, sizeof buf, "%.*g", digits, v);
    if (std::strtod(buf, nullptr) == v) break;
  }
  return buf;
}

std::string toml_string(const std::string& s) {
  std::string out = "\"";
  for (char ch : s) {
    const auto u = static_cast<unsigned char>(ch);
    switch (ch) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\t': out += "\\t"; break;
      case '\r': out += "\\r"; break;
      default:
        if (u < 0x20 || u == 0x7f) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\u%04x", unsigned(u));
          out += buf;
        } else {
          out += ch;
        }
    }
  }
  return out + "\"";
}

Config load_config(const std::string& path, const std::vector<std::string>& overrides) {
  if (path.empty()) return parse_config("", "(defaults)", overrides);
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    throw ConfigError({path + ": is a directory; expected a configuration file (TOML)"});
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ConfigError({path + ": cannot open the configuration file"});
  // Read at most one byte past the limit: a device or a huge file is refused, not slurped.
  std::string text(kMaxConfigBytes + 1, '\0');
  in.read(text.data(), std::streamsize(text.size()));
  text.resize(std::size_t(in.gcount()));
  if (text.size() > kMaxConfigBytes)
    throw ConfigError({path + ": larger than " + std::to_string(kMaxConfigBytes >> 20) +
                       " MiB; not a configuration file"});
  return parse_config(text, path, overrides);
}

std::string to_toml(const Config& c) {
  toml::table t;
  // Every key of the table with a field (config_keys.hpp), then the special ones.
  Config fields = c;  // (the accessors take a Config to write; here they are only read)
  auto section = [&](const std::string& name) -> toml::table& {
    if (!t.contains(name)) t.insert(name, toml::table{});
    return *t[name].as_table();
  };
  for (const ConfigKey& k : config_keys()) {
    toml::table& sec = section(k.section());
    std::visit(
        [&](auto&& field) {
          using F = std::decay_t<decltype(field)>;
          if constexpr (std::is_same_v<F, std::uint64_t& (*)(Config&)>) sec.insert(k.key(), (long long)field(fields));
          else if constexpr (!std::is_same_v<F, std::monostate>) sec.insert(k.key(), field(fields));
        },
        k.field);
  }
  if (!c.protocol.empty()) t["flow"].as_table()->erase("boundaries");  // each segment has its own
  if (c.system.box == "aspect")
    t["system"].as_table()->insert("box", toml::array{c.system.box_aspect.x, c.system.box_aspect.y,
                                                      c.system.box_aspect.z});
  else
    t["system"].as_table()->insert("box", c.system.box);
  if (c.flow.control == "stress") t["flow"].as_table()->insert("stress", c.flow.stress);
  if (c.flow.control == "pressure") t["flow"].as_table()->insert("pressure", c.flow.pressure);
  if (c.flow.type == "general") {
    toml::array g;
    for (int i = 0; i < 3; ++i)
      g.push_back(toml::array{c.flow.gradient(i, 0), c.flow.gradient(i, 1), c.flow.gradient(i, 2)});
    t["flow"].as_table()->insert("gradient", std::move(g));
  }
  if (!c.protocol.empty()) {
    toml::array segments;
    for (const auto& seg : c.protocol) {
      toml::table st{{"flow", seg.flow}, {"boundaries", seg.boundaries}};
      if (seg.oscillatory) {
        st.insert("amplitude", seg.amplitude);
        st.insert("frequency", seg.frequency);
        st.insert("cycles", seg.cycles);
      } else {
        st.insert("rate", seg.rate);
        st.insert("strain", seg.strain);
      }
      if (seg.flow == "general") {
        toml::array g;
        for (int i = 0; i < 3; ++i)
          g.push_back(toml::array{seg.gradient(i, 0), seg.gradient(i, 1), seg.gradient(i, 2)});
        st.insert("gradient", std::move(g));
      }
      segments.push_back(std::move(st));
    }
    t.insert("protocol", std::move(segments));
  }
  if (c.run.dt > 0.0) t["run"].as_table()->insert("dt", c.run.dt);
  else t["run"].as_table()->insert("dt", "auto");
  t["run"].as_table()->insert("window", toml::array{c.run.window_start, c.run.window_end});
  std::ostringstream s;
  s << toml::toml_formatter{t};
  return s.str() + "\n";
}

}  // namespace rheodem
