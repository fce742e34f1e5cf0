#include "probes/results_table.hpp"

#include <fmt/format.h>

#include <cmath>
#include <stdexcept>

#include "probes/columns.hpp"
#include "solver/io/io_util.hpp"
#include "solver/version.hpp"

namespace cp {

using io::json_string;

void ResultsTable::write(const std::string& stem) const {
  std::vector<ColumnInfo> info;
  for (const auto& n : names) {
    auto c = find_column(n);
    // A programming error, not bad input: every column must be in probes/columns.cpp (and so in docs/outputs.md).
    if (!c) throw std::logic_error("results table " + stem + ": column '" + n + "' is not in the column dictionary");
    if (auto m = meaning.find(n); m != meaning.end()) c->unit = m->second.first, c->description = m->second.second;
    info.push_back(*c);
  }
  const size_t rows = cols.empty() ? 0 : cols[0].size();
  for (size_t c = 0; c < cols.size(); ++c) {
    if (cols[c].size() != rows) throw std::logic_error("results table " + stem + ": column '" + names[c] + "' has a different length");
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
  for (size_t r = 0; r < rows; ++r) {
    for (size_t c = 0; c < names.size(); ++c)
      csv += (c ? "," : "") + (info[c].integer ? fmt::format("{}", (int64_t)cols[c][r]) : fmt::format("{:.17g}", cols[c][r]));
    csv += "\n";
  }
  // JSON sidecar: the metadata and each column's unit, type and meaning.
  std::string js = "{\n  \"attributes\": {";
  bool first = true;
  for (const auto& [k, v] : meta) js += (first ? "\n    " : ",\n    ") + json_string(k) + ": " + json_string(v), first = false;
  js += "\n  },\n  \"columns\": [";
  for (size_t c = 0; c < names.size(); ++c)
    js += fmt::format("{}\n    {{\"name\": {}, \"unit\": {}, \"type\": \"{}\", \"description\": {}}}", c ? "," : "", json_string(names[c]),
                      json_string(info[c].unit), info[c].integer ? "int64" : "float64", json_string(info[c].description));
  js += "\n  ]\n}\n";
  io::write_text_atomic(stem + ".csv", csv, "results table");
  io::write_text_atomic(stem + ".json", js, "results table metadata");
  const std::string path = stem + ".h5", tmp = io::tmp_path(path);
  try {
    io::H5 f(io::file_create(tmp), H5Fclose, "cannot create " + tmp);
    for (size_t c = 0; c < names.size(); ++c) {
      if (info[c].integer) {
        std::vector<int64_t> v(cols[c].begin(), cols[c].end());
        io::write_array<int64_t>(f, names[c], v);
      } else {
        io::write_array<double>(f, names[c], cols[c]);
      }
      io::H5 ds(H5Dopen2(f, names[c].c_str(), H5P_DEFAULT), H5Dclose, "cannot open " + names[c]);
      io::set_attr(ds, "units", info[c].unit);
      io::set_attr(ds, "description", info[c].description);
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
