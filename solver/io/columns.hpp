// The column dictionary of crushprobe's result tables (issue 16): every column any table writes, with its unit,
// storage type and meaning. ResultsTable::write takes units, types and descriptions from here (CSV sidecar,
// HDF5 attributes) and refuses a column that is not listed; docs/outputs.md is generated from it
// (tests/test_columns.cpp checks that the file is current).
#pragma once
#include <optional>
#include <string>
#include <vector>

namespace cp {

struct ColumnInfo {
  std::string pattern;      // the name, or a pattern: <m> = a probe model tag (ref, ep, e, lu_ref, ...), [xyz] one axis
  std::string unit;         // SI; "-" dimensionless, "1" a count or flag
  bool integer = false;     // stored as int64 in HDF5 (counts, ids, steps, flags, codes)
  std::string description;
  bool text = false;        // a string column (a stage name): quoted in the CSV when needed, strings in HDF5
  const char* type() const { return text ? "string" : integer ? "int64" : "float64"; }
};

const std::vector<ColumnInfo>& column_dictionary();
// The entry whose pattern matches `name`, or nothing.
std::optional<ColumnInfo> find_column(const std::string& name);
// docs/outputs.md: the tables and the dictionary as Markdown.
std::string columns_markdown();

}  // namespace cp
