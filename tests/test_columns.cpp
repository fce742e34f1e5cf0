// Self-describing result tables (solver/io/columns.hpp, solver/io/results_table.cpp): every column an envelope writes is
// in the dictionary, docs/outputs.md is the dictionary's current rendering, and a written table carries units in
// its JSON sidecar and HDF5 attributes, integer types for counts, and a CSV that numpy and pandas read with default
// options (checked with Debian's python3 through paper_figures/crushprobe_io.py).
#include <gtest/gtest.h>
#include <hdf5.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "solver/io/columns.hpp"
#include "probes/envelope.hpp"
#include "solver/io/results_table.hpp"

namespace fs = std::filesystem;
using namespace cp;

namespace {
std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}
}  // namespace

TEST(Columns, EnvelopeTablesUseOnlyDictionaryColumns) {
  Envelope env;
  env.probes.resize(3);
  env.grains = 100;
  for (const ResultsTable& t : {env.table(), env.summary()})
    for (const auto& n : t.names) EXPECT_TRUE(find_column(n).has_value()) << n;
  env.plane = "deviatoric";  // issue 17: the deviatoric-plane columns are in the dictionary with their units
  for (const ResultsTable& t : {env.table(), env.summary()})
    for (const auto& n : t.names) EXPECT_TRUE(find_column(n).has_value()) << n;
  EXPECT_EQ(find_column("theta_de_pc_deg")->unit, "deg");
  EXPECT_EQ(find_column("de_d2_ref")->unit, "-");
  EXPECT_EQ(find_column("dsigma_mean")->unit, "Pa");
  EXPECT_FALSE(find_column("no_such_column").has_value());
  EXPECT_FALSE(find_column("de_q_ref").has_value());
  // Specific names before the model patterns: events_fraction_ref is a fraction, not a count.
  EXPECT_FALSE(find_column("events_fraction_ref")->integer);
  EXPECT_TRUE(find_column("events_ref")->integer);
  EXPECT_EQ(find_column("dsigma_z")->unit, "Pa");
}

TEST(Columns, DocsOutputsIsCurrent) {
  const fs::path doc = fs::path(CRUSHPROBE_SOURCE_DIR) / "docs" / "outputs.md";
  if (std::getenv("CRUSHPROBE_UPDATE_DOCS")) {
    std::ofstream(doc) << columns_markdown();
  }
  EXPECT_EQ(slurp(doc), columns_markdown()) << "docs/outputs.md is stale: rerun this test with CRUSHPROBE_UPDATE_DOCS=1";
}

TEST(Columns, WrittenTableIsSelfDescribing) {
  const fs::path dir = fs::temp_directory_path() / ("crushprobe_columns_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  ResultsTable t;
  t.add("alpha_sigma_deg", {0.0, 22.5});
  t.add("dsigma_z", {3.15e5, NAN});
  t.add("events_ref", {0, 12});
  t.add("d", {1e-4, 2e-4});
  t.meaning["d"] = {"m", "sieve size"};  // a table-specific meaning replaces the dictionary's
  t.attrs["note"] = "a \"quoted\" value";
  const std::string stem = (dir / "env").string();
  t.write(stem);
  const std::string csv = slurp(stem + ".csv");
  EXPECT_EQ(csv.substr(0, csv.find('\n')), "alpha_sigma_deg,dsigma_z,events_ref,d");
  EXPECT_NE(csv.find("22.5,nan,12,0.00020000000000000001\n"), std::string::npos) << csv;
  hid_t f = H5Fopen((stem + ".h5").c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  hid_t ds = H5Dopen2(f, "events_ref", H5P_DEFAULT);
  hid_t ty = H5Dget_type(ds);
  EXPECT_EQ(H5Tget_class(ty), H5T_INTEGER);
  EXPECT_EQ(H5Tget_size(ty), 8u);
  EXPECT_GT(H5Aexists(ds, "units"), 0);
  H5Tclose(ty), H5Dclose(ds), H5Fclose(f);
  const std::string py = std::string("import sys; sys.path.insert(0, '") + CRUSHPROBE_SOURCE_DIR + "/paper_figures'); "
                         "import numpy as np, pandas as pd, crushprobe_io as c; s = '" + stem + "'; "
                         "a = np.genfromtxt(s + '.csv', delimiter=',', names=True); assert a['events_ref'][1] == 12; "
                         "d = pd.read_csv(s + '.csv'); assert list(d.columns) == ['alpha_sigma_deg', 'dsigma_z', 'events_ref', 'd']; "
                         "assert np.isnan(d['dsigma_z'][1]); t = c.read_table(s); "
                         "assert t.attrs['units']['dsigma_z'] == 'Pa', t.attrs; assert t.attrs['units']['d'] == 'm'; "
                         "assert t.attrs['attributes']['note'] == 'a \"quoted\" value'; "
                         "assert t.attrs['attributes']['format_version'] == '2'; print('python ok')";
  std::ofstream(dir / "check.py") << py << "\n";
  EXPECT_EQ(std::system(("/usr/bin/python3 " + (dir / "check.py").string()).c_str()), 0);
  // A column outside the dictionary is a programming error, and nothing is written for it.
  ResultsTable bad;
  bad.add("no_such_column", {1.0});
  EXPECT_THROW(bad.write((dir / "bad").string()), std::logic_error);
  EXPECT_FALSE(fs::exists(dir / "bad.csv"));
  ResultsTable frac;
  frac.add("events_ref", {1.5});  // a count that is not an integer
  EXPECT_THROW(frac.write((dir / "frac").string()), std::logic_error);
  fs::remove_all(dir);
}
