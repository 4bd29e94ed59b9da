// Time series: one CSV row per output interval. Numbers are written with 17
// significant digits so a resumed run can re-read its rows exactly.
#pragma once

#include <fstream>
#include <string>
#include <vector>

#include "sim/simulation.hpp"

namespace rheodem {

// Column names, in order.
const std::vector<std::string>& timeseries_columns();

// Index of a named column (throws if unknown).
int timeseries_column(const std::string& name);

// The row of values for a sample, aligned with timeseries_columns().
std::vector<double> timeseries_row(const Sample& s);

class TimeSeriesWriter {
 public:
  // Opens `path`; when `resume_step` >= 0 keeps the rows up to that step (returned
  // through `kept`) and appends after them, otherwise starts a new file.
  TimeSeriesWriter(const std::string& path, long resume_step, std::vector<std::vector<double>>* kept);
  void write(const std::vector<double>& row);
  void flush() { out_.flush(); }

 private:
  std::ofstream out_;
};

// Reads a time series written by TimeSeriesWriter (header checked).
std::vector<std::vector<double>> read_timeseries(const std::string& path);

}  // namespace rheodem
