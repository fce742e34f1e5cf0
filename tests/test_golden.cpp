// Golden regression: the crushprobe program run on two tiny default-model jobs (tests/golden/*.toml: a crushing
// oedometric run and a probe envelope with crushing probes), every CSV output compared with the stored reference
// (tests/golden/<case>/*.csv, made by the build before the refactor of issue 13). The references change only by
//   build/tests/test_golden --update
// which rewrites them from this build's outputs (then say why in the commit).
// Tolerance 1e-12 relative per value: on this machine and build the outputs are bit-identical (any thread count);
// the margin admits only last-bit differences another compiler or libm (pow, exp, log of the strength draws and
// fits) may make, 1e6 below any change of the physics. The header line is compared as text; metadata moved from
// '# key: value' lines (references before table format 2) into JSON sidecars, so '#' lines are skipped.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace fs = std::filesystem;

namespace {
bool g_update = false;
constexpr double kTol = 1e-12;

std::vector<std::string> lines_of(const fs::path& p) {
  std::ifstream in(p);
  std::vector<std::string> v;
  for (std::string l; std::getline(in, l);)
    if (l.rfind("#", 0) != 0) v.push_back(l);
  return v;
}
std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> v;
  std::stringstream ss(s);
  for (std::string f; std::getline(ss, f, ',');) v.push_back(f);
  return v;
}

// Compares one CSV with its reference; returns the largest relative difference of a value.
double compare_csv(const fs::path& ref, const fs::path& got) {
  const auto a = lines_of(ref), b = lines_of(got);
  EXPECT_EQ(a.size(), b.size()) << got;
  double worst = 0;
  for (size_t k = 0; k < std::min(a.size(), b.size()); ++k) {
    if (a[k].empty() || a[k][0] == '#' || k == 0 || std::isalpha((unsigned char)a[k][0])) {
      EXPECT_EQ(a[k], b[k]) << got << " line " << k + 1;
      continue;
    }
    const auto fa = split(a[k]), fb = split(b[k]);
    EXPECT_EQ(fa.size(), fb.size()) << got << " line " << k + 1;
    for (size_t j = 0; j < std::min(fa.size(), fb.size()); ++j) {
      const double x = std::strtod(fa[j].c_str(), nullptr), y = std::strtod(fb[j].c_str(), nullptr);
      if (x == y || (std::isnan(x) && std::isnan(y))) continue;  // equal (infinities too)
      const double scale = std::max(std::abs(x), std::abs(y));
      const double rel = scale > 0 ? std::abs(x - y) / scale : 0.0;
      worst = std::max(worst, rel);
      EXPECT_LE(rel, kTol) << got << " line " << k + 1 << " column " << j + 1 << ": " << fa[j] << " vs " << fb[j];
    }
  }
  return worst;
}

void run_case(const std::string& name) {
  const fs::path src = fs::path(CRUSHPROBE_SOURCE_DIR) / "tests" / "golden";
  const fs::path out = fs::temp_directory_path() / ("crushprobe_golden_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(out);
  const std::string cmd = std::string("'") + CRUSHPROBE_EXE + "' run '" + (src / (name + ".toml")).string() + "' -o '" +
                          out.string() + "' > '" + out.string() + ".log' 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  const fs::path ref = src / name;
  size_t n = 0;
  for (const auto& e : fs::directory_iterator(out)) {
    if (e.path().extension() != ".csv") continue;
    const fs::path r = ref / e.path().filename();
    if (g_update) {
      fs::copy_file(e.path(), r, fs::copy_options::overwrite_existing);
    } else {
      ASSERT_TRUE(fs::exists(r)) << "no reference for " << e.path().filename() << " (run with --update to add it)";
      const double worst = compare_csv(r, e.path());
      std::printf("%s/%s: largest relative difference %.3g\n", name.c_str(), e.path().filename().c_str(), worst);
    }
    ++n;
  }
  size_t nref = 0;
  for (const auto& e : fs::directory_iterator(ref)) nref += e.path().extension() == ".csv";
  EXPECT_EQ(n, nref) << "the run wrote another set of CSV files than the reference holds";
  EXPECT_GE(n, 4u);
  fs::remove_all(out);
  fs::remove(out.string() + ".log");
}
}  // namespace

TEST(Golden, TinyCrushingRunMatchesTheReference) { run_case("crushing"); }
TEST(Golden, TinyProbeEnvelopeMatchesTheReference) { run_case("probe"); }

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  for (int k = 1; k < argc; ++k) g_update |= std::string(argv[k]) == "--update";
  if (g_update) std::printf("test_golden: --update: the references in tests/golden/ are rewritten from this build\n");
  return RUN_ALL_TESTS();
}
