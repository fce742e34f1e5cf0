#include "probes/results_table.hpp"

#include <fmt/core.h>

#include "solver/io/io_util.hpp"
#include "solver/version.hpp"

namespace cp {

void ResultsTable::write(const std::string& stem) const {
  std::map<std::string, std::string> meta = attrs;
  meta["crushprobe_version"] = version_string();
  std::string csv;
  for (const auto& [k, v] : meta) csv += "# " + k + ": " + v + "\n";
  for (size_t c = 0; c < names.size(); ++c) csv += (c ? "," : "") + names[c];
  csv += "\n";
  const size_t rows = cols.empty() ? 0 : cols[0].size();
  for (size_t r = 0; r < rows; ++r) {
    for (size_t c = 0; c < names.size(); ++c) csv += (c ? "," : "") + fmt::format("{:.17g}", cols[c][r]);
    csv += "\n";
  }
  io::write_text_atomic(stem + ".csv", csv, "results table");
  const std::string path = stem + ".h5", tmp = io::tmp_path(path);
  try {
    io::H5 f(H5Fcreate(tmp.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), H5Fclose, "cannot create " + tmp);
    for (size_t c = 0; c < names.size(); ++c) io::write_array<double>(f, names[c], cols[c]);
    for (const auto& [k, v] : meta) io::set_attr(f, k, v);
    f.close("cannot close " + tmp);
    io::commit_tmp(tmp, path);
  } catch (const std::exception& e) {
    std::remove(tmp.c_str());
    throw InputError(path + ": cannot write results table: " + e.what());
  }
}

}  // namespace cp
