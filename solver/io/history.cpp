#include "solver/io/history.hpp"

#include <fmt/format.h>

#include <cstdio>
#include <cstdlib>
#include <iterator>
#include <utility>

#include "solver/io/results_table.hpp"

namespace cp {

namespace {

// The columns in their order; units, types and meanings come from the column dictionary (solver/io/columns.cpp).
// Signs as in State: stresses and strains compression positive.
struct Column {
  const char* name;
  double (*real)(const HistoryRow&);    // set for real columns
  uint64_t (*count)(const HistoryRow&); // set for integer columns
};

const Column kColumns[] = {
    {"time", [](const HistoryRow& r) { return r.s.time; }, nullptr},
    {"step", nullptr, [](const HistoryRow& r) { return r.s.step; }},
    {"stage", nullptr, nullptr},
    {"sx", [](const HistoryRow& r) { return r.s.stress[0]; }, nullptr},
    {"sy", [](const HistoryRow& r) { return r.s.stress[1]; }, nullptr},
    {"sz", [](const HistoryRow& r) { return r.s.stress[2]; }, nullptr},
    {"ex", [](const HistoryRow& r) { return r.s.strain[0]; }, nullptr},
    {"ey", [](const HistoryRow& r) { return r.s.strain[1]; }, nullptr},
    {"ez", [](const HistoryRow& r) { return r.s.strain[2]; }, nullptr},
    {"porosity", [](const HistoryRow& r) { return r.s.porosity; }, nullptr},
    {"coordination", [](const HistoryRow& r) { return r.s.coordination; }, nullptr},
    {"mech_coordination", [](const HistoryRow& r) { return r.s.mech_coordination; }, nullptr},
    {"ufr", [](const HistoryRow& r) { return r.s.ufr; }, nullptr},
    {"kinetic", [](const HistoryRow& r) { return r.s.kinetic; }, nullptr},
    {"contacts", nullptr, [](const HistoryRow& r) { return r.s.contacts; }},
    {"sliding", nullptr, [](const HistoryRow& r) { return r.s.sliding; }},
    {"particles", nullptr, [](const HistoryRow& r) { return r.s.particles; }},
};

}  // namespace

HistoryWriter::HistoryWriter(std::string stem, double density_scale) : stem_(std::move(stem)), density_scale_(density_scale) {}

void HistoryWriter::add(const std::string& stage, const State& s) { rows_.push_back({stage, s}); }

// The rows of a history CSV this writer wrote (a resumed run continues its history): every value was written
// with %.17g, so strtod gives the same bits back; unquoted stage names only (the solver's own stage names).
// Reads format 2 (one header line) and format 1 (a '#' provenance line, then "name [unit]" headers).
size_t HistoryWriter::load_csv() {
  std::FILE* f = std::fopen(csv_path().c_str(), "rb");
  if (!f) throw InputError(csv_path() + ": cannot resume the history: cannot open");
  std::string text;
  char buf[1 << 16];
  for (size_t n; (n = std::fread(buf, 1, sizeof buf, f)) > 0;) text.append(buf, n);
  std::fclose(f);
  rows_.clear();
  size_t line_no = 0, pos = 0;
  bool header = true;
  while (pos < text.size()) {
    const size_t end = text.find('\n', pos);
    const std::string line = text.substr(pos, end == std::string::npos ? std::string::npos : end - pos);
    pos = end == std::string::npos ? text.size() : end + 1;
    ++line_no;
    if (line.empty() || line[0] == '#') continue;  // format 1's provenance line
    if (header) {  // the header line
      header = false;
      continue;
    }
    std::vector<std::string> f;
    for (size_t a = 0;;) {
      const size_t b = line.find(',', a);
      f.push_back(line.substr(a, b == std::string::npos ? std::string::npos : b - a));
      if (b == std::string::npos) break;
      a = b + 1;
    }
    if (f.size() != std::size(kColumns))
      throw InputError(fmt::format("{}: line {}: cannot resume the history: {} fields, expected {}", csv_path(), line_no, f.size(),
                                   std::size(kColumns)));
    HistoryRow r;
    State& s = r.s;
    double* real[] = {&s.time, nullptr, nullptr, &s.stress[0], &s.stress[1], &s.stress[2], &s.strain[0], &s.strain[1], &s.strain[2],
                      &s.porosity, &s.coordination, &s.mech_coordination, &s.ufr, &s.kinetic, nullptr, nullptr, nullptr};
    uint64_t* count[] = {nullptr, &s.step, nullptr, nullptr, nullptr, nullptr, nullptr, nullptr, nullptr, nullptr, nullptr, nullptr,
                         nullptr, nullptr, &s.contacts, &s.sliding, &s.particles};
    static_assert(std::size(real) == std::size(kColumns) && std::size(count) == std::size(kColumns));
    for (size_t c = 0; c < f.size(); ++c) {
      char* e = nullptr;
      if (real[c]) *real[c] = std::strtod(f[c].c_str(), &e);
      else if (count[c]) *count[c] = std::strtoull(f[c].c_str(), &e, 10);
      else r.stage = f[c];
      if ((real[c] || count[c]) && (e == f[c].c_str() || *e))
        throw InputError(fmt::format("{}: line {}: cannot resume the history: column {}: '{}' is not a number", csv_path(), line_no,
                                     kColumns[c].name, f[c]));
    }
    rows_.push_back(r);
  }
  return rows_.size();
}

void HistoryWriter::set_attribute(const std::string& key, const std::string& value) { attrs_[key] = value; }

void HistoryWriter::write() const {
  // A results table (solver/io/results_table.hpp): CSV with one header line, JSON sidecar, HDF5 with units and
  // descriptions; %.17g, so that every double is read back exactly (load_csv).
  ResultsTable t;
  for (const Column& col : kColumns) {
    std::vector<double> v;
    std::vector<std::string> s;
    for (const HistoryRow& r : rows_) {
      if (col.real) v.push_back(col.real(r));
      else if (col.count) v.push_back((double)col.count(r));  // counts and steps below 2^53: exact
      else s.push_back(r.stage);
    }
    if (col.real || col.count) t.add(col.name, std::move(v));
    else t.add_text(col.name, std::move(s));
  }
  t.attrs = attrs_;
  t.attrs["table"] = "history";
  t.attrs["density_scale"] = fmt::format("{:.17g}", density_scale_);
  t.write(stem_);
}

}  // namespace cp
