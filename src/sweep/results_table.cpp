#include "sweep/results_table.hpp"

#include "io/output_file.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <nlohmann/json.hpp>
#include <set>

#include "observables/flow_observables.hpp"
#include "sweep/sweep_runner.hpp"

namespace rheodem {

namespace {
namespace fs = std::filesystem;
using json = nlohmann::json;

Cell cell_of(const json& v) {
  if (v.is_number()) return v.get<double>();
  if (v.is_boolean()) return v.get<bool>() ? 1.0 : 0.0;
  if (v.is_string()) return v.get<std::string>();
  return v.dump();
}

Cell literal_cell(const std::string& lit) {
  if (!lit.empty() && lit.front() == '"') return lit.substr(1, lit.size() - 2);
  if (lit == "true") return 1.0;
  if (lit == "false") return 0.0;
  return std::strtod(lit.c_str(), nullptr);
}

std::string text(const Cell& c) {
  if (const double* d = std::get_if<double>(&c)) {
    char buf[40];
    std::snprintf(buf, sizeof buf, "%.10g", *d);
    return buf;
  }
  return std::get<std::string>(c);
}

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

void write_csv(const std::string& path, const std::vector<std::string>& cols,
               const std::vector<std::map<std::string, Cell>>& rows) {
  std::ostringstream out;
  for (std::size_t k = 0; k < cols.size(); ++k) out << (k ? "," : "") << csv_field(cols[k]);
  out << '\n';
  for (const auto& r : rows) {
    for (std::size_t k = 0; k < cols.size(); ++k) {
      const auto it = r.find(cols[k]);
      out << (k ? "," : "") << (it == r.end() ? std::string() : csv_field(text(it->second)));
    }
    out << '\n';
  }
  replace_file(path, out.str());
}

void write_json(const std::string& path, const std::vector<std::map<std::string, Cell>>& rows) {
  json arr = json::array();
  for (const auto& r : rows) {
    json o = json::object();
    for (const auto& [k, v] : r) {
      if (const double* d = std::get_if<double>(&v)) o[k] = std::isfinite(*d) ? json(*d) : json(nullptr);
      else o[k] = std::get<std::string>(v);
    }
    arr.push_back(o);
  }
  replace_file(path, arr.dump(1) + "\n");
}

void add_column(std::vector<std::string>& cols, std::set<std::string>& seen, const std::string& c) {
  if (seen.insert(c).second) cols.push_back(c);
}
}  // namespace

ResultsTable results_table(const SweepSpec& spec, const std::vector<SweepRun>& runs,
                           const std::vector<std::string>& dirs) {
  ResultsTable t;
  std::set<std::string> seen;
  for (const char* c : {"run", "directory"}) add_column(t.columns, seen, c);
  for (const auto& a : spec.axes) add_column(t.columns, seen, a.key);
  std::vector<std::string> params, steady, meta;
  for (std::size_t k = 0; k < runs.size(); ++k) {
    const fs::path d(dirs[k]);
    std::ifstream in(d / "summary.json");
    if (!in) continue;
    json s;
    try {
      s = json::parse(in);
      // Finished against the strain the run itself was asked for.
      if (!summary_finished(s, s.at("parameters").at("strain").get<double>())) continue;
    } catch (const std::exception&) {
      continue;  // unreadable or incomplete summary: not a finished run
    }
    std::map<std::string, Cell> row;
    row["run"] = runs[k].name;
    // Relative to the table (which lives in the sweep's output directory), so a committed
    // table still points at its runs from another checkout.
    const fs::path rel = fs::path(dirs[k]).lexically_normal().lexically_relative(fs::path(spec.output).lexically_normal());
    row["directory"] = rel.empty() || *rel.begin() == ".." ? dirs[k] : rel.string();
    for (const auto& [key, lit] : runs[k].point) row[key] = literal_cell(lit);
    for (const auto& [key, v] : s["parameters"].items()) {
      row["param." + key] = cell_of(v);
      params.push_back("param." + key);
    }
    const json& avg = s["steady"]["averages"];
    for (const auto& [key, v] : avg.items()) {
      row[key] = v.value("mean", NAN);
      row[key + "_sem"] = v.value("sem", NAN);
      steady.push_back(key);
    }
    // Viscous-number quantities from the steady means.
    const json& p = s["parameters"];
    const std::string flow = p.value("flow", "shear");
    const double rate = p.value("rate", NAN), eta_f = p.value("eta_f", NAN);
    const double e_mag = p.value("strain_rate_magnitude", NAN);
    const auto kind = flow_kind(flow);
    const double tr = kind ? newtonian_trouton(*kind) : NAN;
    const double tr_p = e_mag / rate;
    auto mean = [&](const char* c) { return avg.contains(c) ? avg[c].value("mean", NAN) : NAN; };
    auto sem = [&](const char* c) { return avg.contains(c) ? avg[c].value("sem", NAN) : NAN; };
    const double P = mean("P"), eta = mean("eta_rel");
    const double rel_p = sem("P") / std::abs(P), rel_eta = sem("eta_rel") / std::abs(eta);
    const double sigma = eta * eta_f * rate;  // the flow's scalar stress
    const double rel_ratio = std::sqrt(rel_p * rel_p + rel_eta * rel_eta);
    const std::pair<const char*, std::pair<double, double>> derived[] = {
        {"I_v", {eta_f * rate / P, rel_p}},
        {"tau", {sigma / P, rel_ratio}},
        {"I_v_prime", {eta_f * e_mag / P, rel_p}},
        {"tau_prime", {(sigma / tr) / (P / tr_p), rel_ratio}},
        {"Tr_newtonian", {tr, 0.0}},
        {"Tr_p", {tr_p, 0.0}}};
    for (const auto& [name, vr] : derived) {
      row[name] = vr.first;
      row[std::string(name) + "_sem"] = std::abs(vr.first) * vr.second;
    }
    row["window_start"] = s["steady"]["window"][0].get<double>();
    row["window_end"] = s["steady"]["window"][1].get<double>();
    row["window_complete"] = s["steady"].value("window_complete", false) ? 1.0 : 0.0;
    row["rheodem_revision"] = s.value("rheodem_revision", "unknown");
    const json& r = s["run"];
    row["stop"] = r.value("stop", "");
    row["final_strain"] = r.value("final_strain", NAN);
    row["wall_seconds"] = r.value("wall_seconds", NAN);
    row["threads"] = r.value("threads", NAN);
    row["particle_steps_per_second"] = r.value("particle_steps_per_second", NAN);
    t.rows.push_back(std::move(row));
  }
  std::sort(params.begin(), params.end());
  std::sort(steady.begin(), steady.end());
  for (const auto& c : params) add_column(t.columns, seen, c);
  for (const auto& c : steady) {
    add_column(t.columns, seen, c);
    add_column(t.columns, seen, c + "_sem");
  }
  for (const char* c : {"I_v", "tau", "I_v_prime", "tau_prime", "Tr_newtonian", "Tr_p"}) {
    add_column(t.columns, seen, c);
    add_column(t.columns, seen, std::string(c) + "_sem");
  }
  for (const char* c : {"window_start", "window_end", "window_complete", "rheodem_revision", "stop",
                        "final_strain", "wall_seconds", "threads", "particle_steps_per_second"})
    add_column(t.columns, seen, c);

  // Ensembles: rows sharing every grid value except the seed.
  std::vector<std::string> keys;
  for (const auto& a : spec.axes)
    if (a.key != "system.seed") keys.push_back(a.key);
  std::vector<std::string> quantities = steady;
  quantities.erase(std::unique(quantities.begin(), quantities.end()), quantities.end());
  for (const char* c : {"I_v", "tau", "I_v_prime", "tau_prime"}) quantities.push_back(c);
  std::map<std::string, std::vector<const std::map<std::string, Cell>*>> groups;
  std::vector<std::string> order;
  for (const auto& row : t.rows) {
    std::string id;
    for (const auto& k : keys) id += text(row.at(k)) + "|";
    if (!groups.count(id)) order.push_back(id);
    groups[id].push_back(&row);
  }
  t.ensemble_columns = keys;
  t.ensemble_columns.push_back("seeds");
  for (const auto& q : quantities)
    for (const char* s : {"_mean", "_min", "_max", "_sem"}) t.ensemble_columns.push_back(q + s);
  for (const auto& id : order) {
    const auto& members = groups[id];
    std::map<std::string, Cell> e;
    for (const auto& k : keys) e[k] = members.front()->at(k);
    e["seeds"] = double(members.size());
    for (const auto& q : quantities) {
      std::vector<double> v;
      for (const auto* m : members) {
        const auto it = m->find(q);
        if (it != m->end())
          if (const double* d = std::get_if<double>(&it->second); d && std::isfinite(*d)) v.push_back(*d);
      }
      if (v.empty()) continue;
      double sum = 0.0;
      for (double x : v) sum += x;
      const double m = sum / double(v.size());
      double ss = 0.0;
      for (double x : v) ss += (x - m) * (x - m);
      e[q + "_mean"] = m;
      e[q + "_min"] = *std::min_element(v.begin(), v.end());
      e[q + "_max"] = *std::max_element(v.begin(), v.end());
      e[q + "_sem"] = v.size() > 1 ? std::sqrt(ss / double(v.size() - 1) / double(v.size())) : NAN;
    }
    t.ensemble.push_back(std::move(e));
  }
  return t;
}

void write_results_table(const ResultsTable& t, const std::string& directory) {
  const fs::path d(directory);
  fs::create_directories(d);
  write_csv((d / "results.csv").string(), t.columns, t.rows);
  write_json((d / "results.json").string(), t.rows);
  write_csv((d / "ensemble.csv").string(), t.ensemble_columns, t.ensemble);
  write_json((d / "ensemble.json").string(), t.ensemble);
}

}  // namespace rheodem
