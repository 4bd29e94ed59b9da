#include "io/timeseries.hpp"

#include <cstdlib>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "config/derived.hpp"

namespace rheodem {

namespace {
const char* kComponents[6] = {"xx", "yy", "zz", "xy", "xz", "yz"};
const int kIndex[6][2] = {{0, 0}, {1, 1}, {2, 2}, {0, 1}, {0, 2}, {1, 2}};

void add_tensor(std::vector<double>& row, const Mat3& m) {
  const Mat3 s = symmetric_part(m);
  for (const auto& ij : kIndex) row.push_back(s(ij[0], ij[1]));
}

// Parses one row; false when it is not `columns` numbers separated by commas.
bool parse_row(const std::string& line, std::size_t columns, std::vector<double>& row) {
  row.clear();
  const char* p = line.c_str();
  const char* end = p + line.size();
  while (p < end) {
    char* next = nullptr;
    const double v = std::strtod(p, &next);  // (subnormals read back as written)
    if (next == p) return false;
    row.push_back(v);
    p = next;
    if (p == end) break;
    if (*p != ',') return false;
    ++p;
    if (p == end) return false;
  }
  return row.size() == columns;
}

std::string format_row(const std::vector<double>& row) {
  std::string out;
  char buf[32];
  for (std::size_t k = 0; k < row.size(); ++k) {
    if (k == 0) std::snprintf(buf, sizeof buf, "%ld", long(row[k]));
    else std::snprintf(buf, sizeof buf, ",%.17g", row[k]);
    out += buf;
  }
  out += '\n';
  return out;
}

// The rows of a series; a last line without its newline that does not parse (a torn
// write) is reported through `torn` instead of failing.
std::vector<std::vector<double>> read_rows(const std::string& path, const TimeSeriesLayout& layout,
                                           std::string* torn) {
  std::error_code ec;
  if (std::filesystem::exists(path, ec) && !std::filesystem::is_regular_file(path, ec))
    throw std::runtime_error(path + ": not a regular file; expected the run's time series");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path + ": cannot open the time series");
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  std::size_t at = text.find('\n');
  if (at == std::string::npos || text.compare(0, at, layout.header()) != 0)
    throw std::runtime_error(path + ": line 1: unexpected time-series header (not a rheodem time series, or of another version)");
  std::vector<std::vector<double>> rows;
  std::vector<double> row;
  int line_no = 1;
  for (std::size_t begin = at + 1; begin < text.size();) {
    ++line_no;
    std::size_t stop = text.find('\n', begin);
    const bool complete = stop != std::string::npos;
    if (!complete) stop = text.size();
    const std::string line = text.substr(begin, stop - begin);
    begin = stop + 1;
    if (line.empty()) continue;
    if (parse_row(line, layout.columns().size(), row)) {
      if (complete) {
        rows.push_back(row);
        continue;
      }
    }
    if (!complete && torn) {
      *torn = path + ": line " + std::to_string(line_no) + ": dropped a torn last row (" +
              std::to_string(line.size()) + " characters without a newline)";
      break;
    }
    throw std::runtime_error(path + ": line " + std::to_string(line_no) + ": malformed time-series row: " +
                             line.substr(0, 120));
  }
  return rows;
}
}  // namespace

TimeSeriesLayout::TimeSeriesLayout(const Config& c) {
  const InteractionSettings laws = interaction_settings(c);
  for (const PairLawInfo& law : kPairLawInfo)
    if (!law.optional || laws.acts(law.law)) laws_.push_back(law.law);
  columns_ = {"step", "strain", "time"};
  std::vector<std::string> parts = {"sigma", "fluid", "drag"};
  for (PairLaw law : laws_) parts.push_back(kPairLawInfo[std::size_t(slot(law))].column);
  for (const std::string& part : parts)
    for (const char* comp : kComponents) columns_.push_back(part + "_" + comp);
  for (const char* name : {"eta_rel", "N1", "N2", "P", "Z", "sliding_fraction", "max_overlap"})
    columns_.push_back(name);
  for (const char* comp : kComponents) columns_.push_back(std::string("A_") + comp);
  columns_.push_back("A_scalar");
  for (const char* name : {"L_x", "L_y", "L_z", "tilt_xy", "segment", "segment_strain", "rate"})
    columns_.push_back(name);
}

std::string TimeSeriesLayout::header() const {
  std::string header;
  for (const auto& c : columns_) header += (header.empty() ? "" : ",") + c;
  return header;
}

int TimeSeriesLayout::column(const std::string& name) const {
  for (std::size_t k = 0; k < columns_.size(); ++k)
    if (columns_[k] == name) return int(k);
  throw std::invalid_argument("no time-series column " + name);
}

std::vector<double> TimeSeriesLayout::row(const Sample& s) const {
  std::vector<double> row = {double(s.step), s.strain, s.time};
  add_tensor(row, s.stress.total());
  add_tensor(row, s.stress.fluid);
  add_tensor(row, s.stress.drag);
  for (PairLaw law : laws_) add_tensor(row, s.stress.of(law));
  row.push_back(s.flow.viscosity);
  row.push_back(s.flow.n1);
  row.push_back(s.flow.n2);
  row.push_back(s.flow.pressure);
  row.push_back(s.contacts.mean_contacts);
  row.push_back(s.contacts.sliding_fraction);
  row.push_back(s.contacts.max_overlap);
  add_tensor(row, s.contacts.fabric);
  row.push_back(s.scalar_fabric);
  row.push_back(s.lattice(0, 0));
  row.push_back(s.lattice(1, 1));
  row.push_back(s.lattice(2, 2));
  row.push_back(s.lattice(0, 1));
  row.push_back(double(s.segment));
  row.push_back(s.segment_strain);
  row.push_back(s.rate);
  return row;
}

std::vector<std::vector<double>> read_timeseries(const std::string& path, const TimeSeriesLayout& layout) {
  return read_rows(path, layout, nullptr);
}

TimeSeriesWriter::TimeSeriesWriter(const std::string& path, const TimeSeriesLayout& layout)
    : out_(path, /*truncate=*/true) {
  out_.write(layout.header() + "\n");
}

TimeSeriesWriter::TimeSeriesWriter(const std::string& path, const TimeSeriesLayout& layout, long resume_step,
                                   long expected_rows, std::vector<std::vector<double>>* kept, std::string* note) {
  std::string torn;
  std::vector<std::vector<double>> rows;
  for (auto& r : read_rows(path, layout, &torn))
    if (long(r[0]) <= resume_step) rows.push_back(std::move(r));
  if (expected_rows >= 0 && long(rows.size()) != expected_rows)
    throw std::runtime_error(path + ": holds " + std::to_string(rows.size()) + " rows up to step " +
                             std::to_string(resume_step) + ", but the checkpoint was written after " +
                             std::to_string(expected_rows) + ": " +
                             (long(rows.size()) < expected_rows ? "rows were lost" : "rows are duplicated") +
                             " (the file was replaced or edited); restore it or rerun");
  std::string text = layout.header() + "\n";
  for (const auto& r : rows) text += format_row(r);
  replace_file(path, text);
  out_ = AppendFile(path, /*truncate=*/false);
  if (note) *note = torn;
  if (kept) *kept = std::move(rows);
}

void TimeSeriesWriter::write(const std::vector<double>& row) { out_.write(format_row(row)); }

}  // namespace rheodem
