// History of the macroscopic state: one row per check (stage name + cp::State), written as a results table
// (solver/io/results_table.hpp: <stem>.csv with one header line, <stem>.json, <stem>.h5 with units and
// descriptions; columns in docs/outputs.md), every file replaced atomically.
#pragma once
#include <map>
#include <string>
#include <vector>

#include "solver/simulation.hpp"

namespace cp {

struct HistoryRow {
  std::string stage;
  State s;
};

class HistoryWriter {
 public:
  // Files are <stem>.csv, <stem>.json and <stem>.h5; density_scale (pass sim.prm.density_scale) is an attribute of each.
  explicit HistoryWriter(std::string stem, double density_scale = 1.0);
  void add(const std::string& stage, const State& s);
  // Extra provenance (e.g. "command"): an attribute of the JSON sidecar and of the HDF5 root.
  void set_attribute(const std::string& key, const std::string& value);
  // (Re)write the files with all rows so far; throws InputError("<file>: cannot write ...").
  void write() const;
  // Replace the rows by those of the CSV at csv_path() (a resumed run); returns their count. Throws InputError.
  size_t load_csv();
  const std::vector<HistoryRow>& rows() const { return rows_; }
  void keep_first(size_t n) { if (n < rows_.size()) rows_.resize(n); }  // a resumed run: the rows of its phase
  std::string csv_path() const { return stem_ + ".csv"; }
  std::string h5_path() const { return stem_ + ".h5"; }

 private:
  std::string stem_;
  double density_scale_;
  std::map<std::string, std::string> attrs_;
  std::vector<HistoryRow> rows_;
};

}  // namespace cp
