#include "io/timeseries.hpp"

#include <cstdio>
#include <sstream>
#include <stdexcept>

namespace rheodem {

namespace {
const char* kComponents[6] = {"xx", "yy", "zz", "xy", "xz", "yz"};
const int kIndex[6][2] = {{0, 0}, {1, 1}, {2, 2}, {0, 1}, {0, 2}, {1, 2}};

void add_tensor(std::vector<double>& row, const Mat3& m) {
  const Mat3 s = symmetric_part(m);
  for (const auto& ij : kIndex) row.push_back(s(ij[0], ij[1]));
}

std::vector<std::string> make_columns() {
  std::vector<std::string> c = {"step", "strain", "time"};
  for (const char* part : {"sigma", "fluid", "drag", "lub", "contact"})
    for (const char* comp : kComponents) c.push_back(std::string(part) + "_" + comp);
  for (const char* name : {"eta_rel", "N1", "N2", "P", "Z", "sliding_fraction", "max_overlap"})
    c.push_back(name);
  for (const char* comp : kComponents) c.push_back(std::string("A_") + comp);
  c.push_back("A_scalar");
  for (const char* name : {"L_x", "L_y", "L_z", "tilt_xy", "segment", "segment_strain", "rate"}) c.push_back(name);
  return c;
}

std::vector<double> parse_row(const std::string& line, std::size_t columns) {
  std::vector<double> row;
  std::stringstream ss(line);
  std::string cell;
  while (std::getline(ss, cell, ',')) row.push_back(std::stod(cell));
  if (row.size() != columns) throw std::runtime_error("malformed time-series row: " + line);
  return row;
}
}  // namespace

const std::vector<std::string>& timeseries_columns() {
  static const std::vector<std::string> columns = make_columns();
  return columns;
}

int timeseries_column(const std::string& name) {
  const auto& c = timeseries_columns();
  for (std::size_t k = 0; k < c.size(); ++k)
    if (c[k] == name) return int(k);
  throw std::invalid_argument("no time-series column " + name);
}

std::vector<double> timeseries_row(const Sample& s) {
  std::vector<double> row = {double(s.step), s.strain, s.time};
  add_tensor(row, s.stress.total());
  add_tensor(row, s.stress.fluid);
  add_tensor(row, s.stress.drag);
  add_tensor(row, s.stress.lubrication);
  add_tensor(row, s.stress.contact);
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

std::vector<std::vector<double>> read_timeseries(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open the time series");
  std::string header;
  std::getline(in, header);
  std::string expected;
  for (const auto& c : timeseries_columns()) expected += (expected.empty() ? "" : ",") + c;
  if (header != expected) throw std::runtime_error(path + ": unexpected time-series header");
  std::vector<std::vector<double>> rows;
  std::string line;
  while (std::getline(in, line))
    if (!line.empty()) rows.push_back(parse_row(line, timeseries_columns().size()));
  return rows;
}

TimeSeriesWriter::TimeSeriesWriter(const std::string& path, long resume_step,
                                   std::vector<std::vector<double>>* kept) {
  std::vector<std::vector<double>> rows;
  if (resume_step >= 0) {
    for (auto& r : read_timeseries(path))
      if (long(r[0]) <= resume_step) rows.push_back(std::move(r));
  }
  out_.open(path, std::ios::trunc);
  if (!out_) throw std::runtime_error(path + ": cannot write the time series");
  std::string header;
  for (const auto& c : timeseries_columns()) header += (header.empty() ? "" : ",") + c;
  out_ << header << '\n';
  for (const auto& r : rows) write(r);
  if (kept) *kept = std::move(rows);
}

void TimeSeriesWriter::write(const std::vector<double>& row) {
  char buf[32];
  for (std::size_t k = 0; k < row.size(); ++k) {
    if (k == 0) std::snprintf(buf, sizeof buf, "%ld", long(row[k]));
    else std::snprintf(buf, sizeof buf, ",%.17g", row[k]);
    out_ << buf;
  }
  out_ << '\n';
}

}  // namespace rheodem
