#include "solver/io/results_table.hpp"

#include <fmt/format.h>

#include <cmath>
#include <stdexcept>

#include "solver/io/columns.hpp"
#include "solver/io/io_util.hpp"
#include "solver/version.hpp"

namespace cp {

using io::json_string;

namespace {
// RFC 4180 quoting, only when needed (stage names are normally plain words).
std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}
}  // namespace

void ResultsTable::write(const std::string& stem) const {
  std::vector<ColumnInfo> info;
  for (size_t k = 0; k < names.size(); ++k) {
    const std::string& n = names[k];
    auto c = find_column(n);
    // A programming error, not bad input: every column must be in solver/io/columns.cpp (and so in docs/outputs.md).
    if (!c) throw std::logic_error("results table " + stem + ": column '" + n + "' is not in the column dictionary");
    if (c->text != (text.count(k) > 0))
      throw std::logic_error("results table " + stem + ": column '" + n + "' is " + (c->text ? "" : "not ") + "a text column in the dictionary");
    if (auto m = meaning.find(n); m != meaning.end()) c->unit = m->second.first, c->description = m->second.second;
    info.push_back(*c);
  }
  const size_t nrows = rows();
  for (size_t c = 0; c < cols.size(); ++c) {
    const size_t len = info[c].text ? text.at(c).size() : cols[c].size();
    if (len != nrows) throw std::logic_error("results table " + stem + ": column '" + names[c] + "' has a different length");
    if (info[c].integer)
      for (double v : cols[c])
        if (!(std::isfinite(v) && v == std::floor(v))) throw std::logic_error("results table " + stem + ": integer column '" + names[c] + "' holds " + fmt::format("{}", v));
  }
  std::map<std::string, std::string> meta = attrs;
  meta["format"] = "crushprobe-table";
  meta["format_version"] = "2";
  meta["crushprobe_version"] = version_string();
  // CSV: one header line, no comments (numpy genfromtxt(names=True) and pandas read_csv with default options).
  std::string csv;
  for (size_t c = 0; c < names.size(); ++c) csv += (c ? "," : "") + names[c];
  csv += "\n";
  for (size_t r = 0; r < nrows; ++r) {
    for (size_t c = 0; c < names.size(); ++c) {
      if (c) csv += ",";
      if (info[c].text) csv += csv_field(text.at(c)[r]);
      else if (info[c].integer) csv += fmt::format("{}", (int64_t)cols[c][r]);
      else csv += fmt::format("{:.17g}", cols[c][r]);
    }
    csv += "\n";
  }
  // JSON sidecar: the metadata and each column's unit, type and meaning.
  std::string js = "{\n  \"attributes\": {";
  bool first = true;
  for (const auto& [k, v] : meta) js += (first ? "\n    " : ",\n    ") + json_string(k) + ": " + json_string(v), first = false;
  js += "\n  },\n  \"columns\": [";
  for (size_t c = 0; c < names.size(); ++c)
    js += fmt::format("{}\n    {{\"name\": {}, \"unit\": {}, \"type\": \"{}\", \"description\": {}}}", c ? "," : "", json_string(names[c]),
                      json_string(info[c].unit), info[c].type(), json_string(info[c].description));
  js += "\n  ]\n}\n";
  io::write_text_atomic(stem + ".csv", csv, "results table");
  io::write_text_atomic(stem + ".json", js, "results table metadata");
  const std::string path = stem + ".h5", tmp = io::tmp_path(path);
  try {
    io::H5 f(io::file_create(tmp), H5Fclose, "cannot create " + tmp);
    for (size_t c = 0; c < names.size(); ++c) {
      if (info[c].text) {
        io::write_strings(f, names[c], text.at(c));
      } else if (info[c].integer) {
        std::vector<int64_t> v(cols[c].begin(), cols[c].end());
        io::write_array<int64_t>(f, names[c], v);
      } else {
        io::write_array<double>(f, names[c], cols[c]);
      }
      io::describe(f, names[c], info[c].unit, info[c].description);
    }
    for (const auto& [k, v] : meta) io::set_attr(f, k, v);
    f.close("cannot close " + tmp);
    io::commit_tmp(tmp, path);
  } catch (const std::exception& e) {
    std::remove(tmp.c_str());
    throw InputError(path + ": cannot write results table: " + e.what());
  }
}

}  // namespace cp
