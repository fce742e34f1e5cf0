#include "solver/io/history.hpp"

#include <fmt/format.h>

#include <cstdio>
#include <cstdlib>
#include <iterator>
#include <utility>

#include "solver/io/io_util.hpp"
#include "solver/version.hpp"

namespace cp {

namespace {

// One table drives both formats, so the CSV and HDF5 columns cannot drift apart.
// Signs as in State: stresses and strains compression positive.
struct Column {
  const char* name;
  const char* unit;
  double (*real)(const HistoryRow&);    // set for real columns
  uint64_t (*count)(const HistoryRow&); // set for integer columns
};

const Column kColumns[] = {
    {"time", "s", [](const HistoryRow& r) { return r.s.time; }, nullptr},
    {"step", "-", nullptr, [](const HistoryRow& r) { return r.s.step; }},
    {"stage", "", nullptr, nullptr},
    {"sx", "Pa", [](const HistoryRow& r) { return r.s.stress[0]; }, nullptr},
    {"sy", "Pa", [](const HistoryRow& r) { return r.s.stress[1]; }, nullptr},
    {"sz", "Pa", [](const HistoryRow& r) { return r.s.stress[2]; }, nullptr},
    {"ex", "-", [](const HistoryRow& r) { return r.s.strain[0]; }, nullptr},
    {"ey", "-", [](const HistoryRow& r) { return r.s.strain[1]; }, nullptr},
    {"ez", "-", [](const HistoryRow& r) { return r.s.strain[2]; }, nullptr},
    {"porosity", "-", [](const HistoryRow& r) { return r.s.porosity; }, nullptr},
    {"coordination", "-", [](const HistoryRow& r) { return r.s.coordination; }, nullptr},
    {"mech_coordination", "-", [](const HistoryRow& r) { return r.s.mech_coordination; }, nullptr},
    {"ufr", "-", [](const HistoryRow& r) { return r.s.ufr; }, nullptr},
    {"kinetic", "J", [](const HistoryRow& r) { return r.s.kinetic; }, nullptr},
    {"contacts", "-", nullptr, [](const HistoryRow& r) { return r.s.contacts; }},
    {"sliding", "-", nullptr, [](const HistoryRow& r) { return r.s.sliding; }},
    {"particles", "-", nullptr, [](const HistoryRow& r) { return r.s.particles; }},
};

// RFC 4180 quoting, only when needed (stage names are normally plain words).
std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

std::string one_line(std::string s) {
  for (char& c : s)
    if (c == '\n' || c == '\r') c = ' ';
  return s;
}

}  // namespace

HistoryWriter::HistoryWriter(std::string stem, double density_scale) : stem_(std::move(stem)), density_scale_(density_scale) {}

void HistoryWriter::add(const std::string& stage, const State& s) { rows_.push_back({stage, s}); }

// The rows of a history CSV this writer wrote (a resumed run continues its history): every value was written
// with %.17g, so strtod gives the same bits back; unquoted stage names only (the solver's own stage names).
size_t HistoryWriter::load_csv() {
  std::FILE* f = std::fopen(csv_path().c_str(), "rb");
  if (!f) throw InputError(csv_path() + ": cannot resume the history: cannot open");
  std::string text;
  char buf[1 << 16];
  for (size_t n; (n = std::fread(buf, 1, sizeof buf, f)) > 0;) text.append(buf, n);
  std::fclose(f);
  rows_.clear();
  size_t line_no = 0, pos = 0;
  while (pos < text.size()) {
    const size_t end = text.find('\n', pos);
    const std::string line = text.substr(pos, end == std::string::npos ? std::string::npos : end - pos);
    pos = end == std::string::npos ? text.size() : end + 1;
    if (++line_no <= 2 || line.empty()) continue;  // provenance comment, header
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
  // CSV: one '#' provenance line (pandas comment='#', numpy genfromtxt skip it), then "name [unit]" headers;
  // %.17g so that every double is read back exactly.
  std::string csv = fmt::format("# crushprobe {} history; density_scale={:.17g}", version_string(), density_scale_);
  for (const auto& [k, v] : attrs_) csv += "; " + one_line(k) + "=" + one_line(v);
  csv += "\n";
  for (size_t c = 0; c < std::size(kColumns); ++c)
    csv += fmt::format("{}{}{}", c ? "," : "", kColumns[c].name, *kColumns[c].unit ? fmt::format(" [{}]", kColumns[c].unit) : "");
  csv += "\n";
  for (const HistoryRow& r : rows_) {
    for (size_t c = 0; c < std::size(kColumns); ++c) {
      const Column& col = kColumns[c];
      if (c) csv += ",";
      if (col.real) csv += fmt::format("{:.17g}", col.real(r));
      else if (col.count) csv += fmt::format("{}", col.count(r));
      else csv += csv_field(r.stage);
    }
    csv += "\n";
  }
  io::write_text_atomic(csv_path(), csv, "history");

  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  const std::string path = h5_path(), tmp = io::tmp_path(path);
  bool created = false;
  try {
    errno = 0;
    io::H5 f(io::file_create(tmp), H5Fclose,
             "cannot create " + tmp + ": " + io::errno_text(errno));
    created = true;
    io::set_attr(f, "format", "crushprobe-history");
    io::set_attr(f, "crushprobe_version", version_string());
    io::set_attr(f, "density_scale", density_scale_);
    for (const auto& [k, v] : attrs_) io::set_attr(f, k, v);
    for (const Column& col : kColumns) {
      if (col.real) {
        std::vector<double> v;
        for (const HistoryRow& r : rows_) v.push_back(col.real(r));
        io::write_array(f, col.name, v);
      } else if (col.count) {
        std::vector<uint64_t> v;
        for (const HistoryRow& r : rows_) v.push_back(col.count(r));
        io::write_array(f, col.name, v);
      } else {
        std::vector<std::string> v;
        for (const HistoryRow& r : rows_) v.push_back(r.stage);
        io::write_strings(f, col.name, v);
      }
      io::H5 ds(H5Dopen2(f, col.name, H5P_DEFAULT), H5Dclose, std::string("cannot open ") + col.name);
      io::set_attr(ds, "units", col.unit);
    }
    f.close("cannot close " + tmp);
    io::commit_tmp(tmp, path);
  } catch (const std::exception& e) {
    if (created) std::remove(tmp.c_str());
    throw InputError(path + ": cannot write history: " + e.what());
  }
}

}  // namespace cp
