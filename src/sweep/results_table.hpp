// The results of a sweep as one tidy table: a row per finished run with its grid
// point, every parameter of its summary, the steady averages of every time-series
// column with their block-averaged standard errors, the viscous-number quantities
// (I_v = eta_f rate / P, tau = sigma / P, I_v' = eta_f |E| / P,
// tau' = (sigma / Tr) / (P / Tr_p), Tr Newtonian, Tr_p = |E| / rate; paper section 3.4)
// and run metadata. Runs differing only in system.seed form an ensemble: mean,
// min, max and standard error over seeds of every steady mean.
// Written as results.csv / results.json and ensemble.csv / ensemble.json.
#pragma once

#include <map>
#include <string>
#include <variant>
#include <vector>

#include "sweep/sweep_spec.hpp"

namespace rheodem {

using Cell = std::variant<double, std::string>;

struct ResultsTable {
  std::vector<std::string> columns;              // in order
  std::vector<std::map<std::string, Cell>> rows;  // missing cells stay empty
  std::vector<std::string> ensemble_columns;
  std::vector<std::map<std::string, Cell>> ensemble;
};

// Reads every finished run among `dirs` (aligned with `runs`).
ResultsTable results_table(const SweepSpec& spec, const std::vector<SweepRun>& runs,
                           const std::vector<std::string>& dirs);

void write_results_table(const ResultsTable& t, const std::string& directory);

}  // namespace rheodem
