// A column table written as CSV (one header line), a JSON sidecar (attributes; each column's unit, type and meaning)
// and HDF5 (one dataset per column with units and description), all atomically; columns from solver/io/columns.hpp.
#pragma once
#include <map>
#include <string>
#include <vector>

namespace cp {

struct ResultsTable {
  std::vector<std::string> names;
  std::vector<std::vector<double>> cols;        // one per name (empty for a text column)
  std::map<size_t, std::vector<std::string>> text;  // the text columns (dictionary entries with text = true), by index
  std::map<std::string, std::string> attrs;  // HDF5 file attributes and the JSON sidecar's "attributes", with
                                             // format, format_version and crushprobe_version (solver/version.hpp)
  // A column whose dictionary name means another quantity in this table (gsd tables: "d" is a sieve size in m,
  // not the proximity d): {unit, description} that replace the dictionary's for this table only.
  std::map<std::string, std::pair<std::string, std::string>> meaning;
  void add(const std::string& name, std::vector<double> v) {
    names.push_back(name);
    cols.push_back(std::move(v));
  }
  void add_text(const std::string& name, std::vector<std::string> v) {
    text[names.size()] = std::move(v);
    names.push_back(name);
    cols.emplace_back();
  }
  void write(const std::string& stem) const;  // stem.csv, stem.json, stem.h5 (solver/io/columns.hpp)
  size_t rows() const { return cols.empty() ? 0 : text.count(0) ? text.at(0).size() : cols[0].size(); }
};

}  // namespace cp
