// A column table written as CSV (header with units) and HDF5 (one dataset per column), both atomically.
#pragma once
#include <map>
#include <string>
#include <vector>

namespace cp {

struct ResultsTable {
  std::vector<std::string> names;
  std::vector<std::vector<double>> cols;
  std::map<std::string, std::string> attrs;  // written as HDF5 attributes and as '# key: value' CSV lines, with
                                             // crushprobe_version (solver/version.hpp)
  void add(const std::string& name, std::vector<double> v) {
    names.push_back(name);
    cols.push_back(std::move(v));
  }
  void write(const std::string& stem) const;  // stem.csv, stem.h5
};

}  // namespace cp
