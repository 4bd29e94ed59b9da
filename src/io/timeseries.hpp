// Time series: one CSV row per output interval. Numbers are written with 17
// significant digits so a resumed run can re-read its rows exactly.
#pragma once

#include <string>
#include <vector>

#include "config/config.hpp"
#include "io/output_file.hpp"
#include "observables/sample.hpp"

namespace rheodem {

// The columns of a run's series: step, strain, time; the total stress, its fluid and drag
// parts and one part per pair law (forces/pair_laws.hpp: lubrication and contact always, an
// optional law only where the run uses it, so a run of the paper's model writes the columns
// it always has); then the flow's observables, contacts, fabric and cell.
class TimeSeriesLayout {
 public:
  explicit TimeSeriesLayout(const Config& c);
  const std::vector<std::string>& columns() const { return columns_; }
  // Index of a named column (throws if unknown).
  int column(const std::string& name) const;
  // The row of values for a sample, aligned with columns().
  std::vector<double> row(const Sample& s) const;
  std::string header() const;

 private:
  std::vector<PairLaw> laws_;
  std::vector<std::string> columns_;
};

class TimeSeriesWriter {
 public:
  // A new run: creates `path` with its header.
  TimeSeriesWriter(const std::string& path, const TimeSeriesLayout& layout);
  // A resumed run: keeps the rows of `path` up to `resume_step` (returned through `kept`),
  // replaces the file by them atomically (a kill at any moment leaves the old file or the
  // new one), and appends after them. A torn last row (a kill or a full disk mid-row) is
  // dropped with a message through `note`; any other damage is an error. When
  // `expected_rows` >= 0 (the rows the checkpoint was written after) and fewer are kept,
  // the rows were lost and this throws rather than resume a series with a hole.
  TimeSeriesWriter(const std::string& path, const TimeSeriesLayout& layout, long resume_step, long expected_rows,
                   std::vector<std::vector<double>>* kept, std::string* note);
  void write(const std::vector<double>& row);
  // Makes every row written so far durable (before a checkpoint that counts them).
  void sync() { out_.sync(); }

 private:
  AppendFile out_;
};

// Reads a time series written by TimeSeriesWriter with this layout (header checked).
std::vector<std::vector<double>> read_timeseries(const std::string& path, const TimeSeriesLayout& layout);

}  // namespace rheodem
