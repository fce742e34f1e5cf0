// A column table written as CSV (header with units) and HDF5 (one dataset per column), both atomically.
#pragma once
#include <map>
#include <string>
#include <vector>

namespace cp {

struct ResultsTable {
  std::vector<std::string> names;
  std::vector<std::vector<double>> cols;
  std::map<std::string, std::string> attrs;  // HDF5 file attributes and the JSON sidecar's "attributes", with
                                             // format, format_version and crushprobe_version (solver/version.hpp)
  // A column whose dictionary name means another quantity in this table (gsd tables: "d" is a sieve size in m,
  // not the proximity d): {unit, description} that replace the dictionary's for this table only.
  std::map<std::string, std::pair<std::string, std::string>> meaning;
  void add(const std::string& name, std::vector<double> v) {
    names.push_back(name);
    cols.push_back(std::move(v));
  }
  void write(const std::string& stem) const;  // stem.csv, stem.json, stem.h5 (probes/columns.hpp)
};

}  // namespace cp
