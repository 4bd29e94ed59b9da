// Time series: one CSV row per output interval. Numbers are written with 17
// significant digits so a resumed run can re-read its rows exactly.
#pragma once

#include <string>
#include <vector>

#include "io/output_file.hpp"
#include "observables/sample.hpp"

namespace rheodem {

// Column names, in order.
const std::vector<std::string>& timeseries_columns();

// Index of a named column (throws if unknown).
int timeseries_column(const std::string& name);

// The row of values for a sample, aligned with timeseries_columns().
std::vector<double> timeseries_row(const Sample& s);

class TimeSeriesWriter {
 public:
  // A new run: creates `path` with its header.
  explicit TimeSeriesWriter(const std::string& path);
  // A resumed run: keeps the rows of `path` up to `resume_step` (returned through `kept`),
  // replaces the file by them atomically (a kill at any moment leaves the old file or the
  // new one), and appends after them. A torn last row (a kill or a full disk mid-row) is
  // dropped with a message through `note`; any other damage is an error. When
  // `expected_rows` >= 0 (the rows the checkpoint was written after) and fewer are kept,
  // the rows were lost and this throws rather than resume a series with a hole.
  TimeSeriesWriter(const std::string& path, long resume_step, long expected_rows,
                   std::vector<std::vector<double>>* kept, std::string* note);
  void write(const std::vector<double>& row);
  // Makes every row written so far durable (before a checkpoint that counts them).
  void sync() { out_.sync(); }

 private:
  AppendFile out_;
};

// Reads a time series written by TimeSeriesWriter (header checked).
std::vector<std::vector<double>> read_timeseries(const std::string& path);

}  // namespace rheodem
