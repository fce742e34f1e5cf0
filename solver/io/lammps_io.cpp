#include "solver/io/lammps_io.hpp"

#include <numeric>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <unordered_map>

#include "solver/io/io_util.hpp"
#include "solver/version.hpp"

namespace cp {

// %.17g everywhere: the shortest fixed format that round-trips every double exactly.
namespace {

// The density LAMMPS must integrate with: material density x density_scale, and for grains below
// mass_floor_radius the selective fragment scaling (r_floor / r)^2 (SolverParams), so masses match exactly.
double effective_density(const Simulation& sim, int mat, double r) {
  const double f = r < sim.prm.mass_floor_radius ? (sim.prm.mass_floor_radius / r) * (sim.prm.mass_floor_radius / r) : 1.0;
  return sim.materials[mat].density * sim.prm.density_scale * f;
}

std::vector<std::string> tokens(const std::string& line) {
  std::vector<std::string> t;
  std::istringstream in(line);
  for (std::string s; in >> s;) t.push_back(s);
  return t;
}

struct Parser {
  std::string path;
  size_t line_no = 0;
  [[noreturn]] void fail(const std::string& what) const {
    throw InputError(line_no ? fmt::format("{}:{}: {}", path, line_no, what) : path + ": " + what);
  }
  double real(const std::string& s) const {
    char* end = nullptr;
    const double v = std::strtod(s.c_str(), &end);
    if (end == s.c_str() || *end || !std::isfinite(v)) fail("'" + s + "' is not a finite number");
    return v;
  }
  long long integer(const std::string& s) const {
    char* end = nullptr;
    const long long v = std::strtoll(s.c_str(), &end, 10);
    if (end == s.c_str() || *end) fail("'" + s + "' is not an integer");
    return v;
  }
};

}  // namespace

void write_lammps_data(const Simulation& sim, const std::string& path) {
  const Particles& p = sim.p;
  fmt::memory_buffer b;
  auto out = std::back_inserter(b);
  fmt::format_to(out, "LAMMPS data file (crushprobe {}, step {}, units si, atom_style sphere, density_scale {:.17g})\n\n",
                 version_string(), sim.step_count, sim.prm.density_scale);
  fmt::format_to(out, "{} atoms\n{} atom types\n\n", p.size(), sim.materials.size());
  for (int a = 0; a < 3; ++a)
    fmt::format_to(out, "{:.17g} {:.17g} {}lo {}hi\n", sim.wall_pos[2 * a], sim.wall_pos[2 * a + 1], "xyz"[a], "xyz"[a]);
  fmt::format_to(out, "\nAtoms # sphere\n\n");
  for (size_t k = 0; k < p.size(); ++k)
    fmt::format_to(out, "{} {} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g}\n", p.id[k] + 1, p.mat[k] + 1, 2 * p.r[k],
                   k < p.rho.size() && p.rho[k] > 0 ? p.rho[k] : effective_density(sim, p.mat[k], p.r[k]), p.x[k][0], p.x[k][1], p.x[k][2]);
  fmt::format_to(out, "\nVelocities\n\n");
  for (size_t k = 0; k < p.size(); ++k)
    fmt::format_to(out, "{} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g}\n", p.id[k] + 1, p.v[k][0], p.v[k][1],
                   p.v[k][2], p.w[k][0], p.w[k][1], p.w[k][2]);
  io::write_text_atomic(path, fmt::to_string(b), "LAMMPS data file");
}

void read_lammps_data(Simulation& sim, const std::string& path, const LammpsDataOptions& opt) {
  Parser ps{path};
  std::ifstream in(path);
  if (!in) ps.fail("cannot open LAMMPS data file");
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  if (in.bad()) ps.fail("cannot read LAMMPS data file");
  if (lines.empty()) ps.fail("empty LAMMPS data file");

  long long n_atoms = -1, n_types = -1;
  std::array<bool, 3> have_box{};
  std::array<double, 6> box{};
  Particles p;
  bool have_atoms = false, have_vel = false;
  std::unordered_map<uint64_t, size_t> index;
  size_t i = 1;  // line 1 is the title, ignored as in LAMMPS
  auto next_content = [&](std::string& body, std::string& comment) {
    for (; i < lines.size(); ++i) {
      const size_t h = lines[i].find('#');
      body = lines[i].substr(0, h);
      comment = h == std::string::npos ? "" : lines[i].substr(h + 1);
      if (!tokens(body).empty()) {
        ps.line_no = ++i;
        return true;
      }
    }
    return false;
  };
  std::string body, comment;
  bool in_header = true;
  while (next_content(body, comment)) {
    const auto t = tokens(body);
    const bool atoms = t[0] == "Atoms", vel = t[0] == "Velocities";
    if (t.size() == 1 && (atoms || vel)) {
      in_header = false;
      if (n_atoms < 0 || n_types < 0 || !(have_box[0] && have_box[1] && have_box[2]))
        ps.fail("section " + t[0] + " before the header ('atoms', 'atom types', box bounds)");
      if (atoms && !tokens(comment).empty() && tokens(comment)[0] != "sphere")
        ps.fail("atom style '" + tokens(comment)[0] + "' is not supported (need sphere)");
      if ((atoms && have_atoms) || (vel && have_vel)) ps.fail("duplicate section " + t[0]);
      if (vel && !have_atoms) ps.fail("Velocities before Atoms");
      for (long long r = 0; r < n_atoms; ++r) {
        if (!next_content(body, comment))
          ps.fail(fmt::format("section {}: expected {} rows, found {}", t[0], n_atoms, r));
        const auto c = tokens(body);
        if (atoms) {
          // Image flags (3 more integers) are accepted and ignored: the walls make the box non-periodic.
          if (c.size() != 7 && c.size() != 10) ps.fail("Atoms row needs: id type diameter density x y z");
          const long long id = ps.integer(c[0]), type = ps.integer(c[1]);
          if (id < 1) ps.fail("atom id must be >= 1");
          if (type < 1 || type > n_types || type > (long long)sim.materials.size())
            ps.fail(fmt::format("atom type {} has no material (types 1..{})", type, sim.materials.size()));
          const double d = ps.real(c[2]), rho = ps.real(c[3]);
          if (!(d > 0)) ps.fail("diameter must be > 0");
          if (!(rho > 0)) ps.fail("density must be > 0");
          const double want = effective_density(sim, (int)type - 1, 0.5 * d);
          if (opt.density == LammpsDataOptions::Density::MaterialChecked && std::abs(rho - want) > 1e-12 * want)
            ps.fail(fmt::format("density {:.17g} differs from material density x density_scale (x fragment scaling) = {:.17g}", rho, want));
          const Vec3 x(ps.real(c[4]), ps.real(c[5]), ps.real(c[6]));
          for (int a = 0; a < 3; ++a)
            if (x[a] < box[2 * a] || x[a] > box[2 * a + 1]) ps.fail("atom outside the box");
          if (!index.emplace(id - 1, p.size()).second) ps.fail(fmt::format("duplicate atom id {}", id));
          // d / 2 and 2 r are exact in binary: the radius round-trips bit for bit.
          const size_t q = p.add((uint64_t)(id - 1), x, 0.5 * d, (int32_t)type - 1);
          if (opt.density == LammpsDataOptions::Density::PerAtom) p.rho[q] = rho;
        } else {
          if (c.size() != 7) ps.fail("Velocities row needs: id vx vy vz wx wy wz");
          const auto it = index.find((uint64_t)ps.integer(c[0]) - 1);
          if (it == index.end()) ps.fail("velocity for an unknown atom id " + c[0]);
          p.v[it->second] = Vec3(ps.real(c[1]), ps.real(c[2]), ps.real(c[3]));
          p.w[it->second] = Vec3(ps.real(c[4]), ps.real(c[5]), ps.real(c[6]));
        }
      }
      (atoms ? have_atoms : have_vel) = true;
      continue;
    }
    if (!in_header) ps.fail("unsupported section '" + body + "'");
    if (t.size() == 2 && t[1] == "atoms") {
      n_atoms = ps.integer(t[0]);
      if (n_atoms < 1) ps.fail("need at least one atom");
    } else if (t.size() == 3 && t[1] == "atom" && t[2] == "types") {
      n_types = ps.integer(t[0]);
      if (n_types < 1) ps.fail("need at least one atom type");
    } else if (t.size() == 4 && t[2].size() == 3 && t[2].substr(1) == "lo" && t[3] == t[2].substr(0, 1) + "hi" &&
               (t[2][0] == 'x' || t[2][0] == 'y' || t[2][0] == 'z')) {
      const int a = t[2][0] - 'x';
      box[2 * a] = ps.real(t[0]);
      box[2 * a + 1] = ps.real(t[1]);
      if (!(box[2 * a + 1] > box[2 * a])) ps.fail("box upper bound must exceed the lower one");
      have_box[a] = true;
    } else {
      ps.fail("unsupported header line '" + body + "'");
    }
  }
  ps.line_no = 0;
  if (!have_atoms) ps.fail("missing Atoms section");

  sim.p = std::move(p);
  if (opt.walls == LammpsDataOptions::Walls::FromBox) sim.wall_pos = box;
  sim.wall_vel.fill(0);
  for (auto& ws : sim.wall_shear) ws.clear();
  sim.import_pair_histories({});
  sim.next_id = 0;  // init() raises it to max id + 1
  sim.mark_topology_changed();
}

namespace {
// Appends `b` to `path` in one write, truncating back on failure (no partial frame), or replaces the file.
void write_frame(const std::string& path, const fmt::memory_buffer& b, bool append, const char* what) {
  if (!append) return io::write_text_atomic(path, fmt::to_string(b), what);
  const int fd = ::open(path.c_str(), O_WRONLY | O_APPEND | O_CREAT, 0644);
  if (fd < 0) throw InputError(path + ": cannot write " + what + ": " + io::errno_text(errno));
  struct stat st{};
  if (::fstat(fd, &st) != 0) {
    const int e = errno;
    ::close(fd);
    throw InputError(path + ": cannot write " + what + ": " + io::errno_text(e));
  }
  bool ok = true;
  for (size_t done = 0; ok && done < b.size();) {
    const ssize_t w = ::write(fd, b.data() + done, b.size() - done);
    ok = w > 0;
    done += ok ? (size_t)w : 0;
  }
  ok = ok && ::fsync(fd) == 0;
  if (!ok) {
    const int e = errno;
    const bool rolled_back = ::ftruncate(fd, st.st_size) == 0;
    ::close(fd);
    throw InputError(path + ": cannot write " + what + ": " + io::errno_text(e) + (rolled_back ? "" : " (partial frame left)"));
  }
  ::close(fd);
}
}  // namespace

void write_lammps_dump(const Simulation& sim, const std::string& path, bool append) {
  const Particles& p = sim.p;
  fmt::memory_buffer b;
  auto out = std::back_inserter(b);
  fmt::format_to(out, "ITEM: TIMESTEP\n{}\nITEM: NUMBER OF ATOMS\n{}\nITEM: BOX BOUNDS ff ff ff\n", sim.step_count, p.size());
  for (int a = 0; a < 3; ++a) fmt::format_to(out, "{:.17g} {:.17g}\n", sim.wall_pos[2 * a], sim.wall_pos[2 * a + 1]);
  fmt::format_to(out, "ITEM: ATOMS id type radius x y z vx vy vz omegax omegay omegaz fx fy fz tqx tqy tqz\n");
  // Atoms in id order: the same state gives the same frame from any memory order (a run resumed from a checkpoint).
  std::vector<size_t> order(p.size());
  std::iota(order.begin(), order.end(), size_t{0});
  std::sort(order.begin(), order.end(), [&](size_t i, size_t j) { return p.id[i] < p.id[j]; });
  for (const size_t k : order) {
    fmt::format_to(out, "{} {} {:.17g}", p.id[k] + 1, p.mat[k] + 1, p.r[k]);
    for (const Vec3* v : {&p.x[k], &p.v[k], &p.w[k], &p.f[k], &p.t[k]})
      fmt::format_to(out, " {:.17g} {:.17g} {:.17g}", (*v)[0], (*v)[1], (*v)[2]);
    fmt::format_to(out, "\n");
  }
  write_frame(path, b, append, "LAMMPS dump");
}


DumpFrame contact_frame(const Simulation& sim, ContactSet which, bool last_step) {
  if (!sim.forces_current() && !(last_step && sim.contact_lists_valid()))
    throw InputError("contact output: the grains moved since the last force evaluation (call compute_forces())");
  const Particles& p = sim.p;
  struct Row { uint64_t a, b; int wall; double fn; Vec3 ft; bool sliding; Vec3 h; double U; };
  std::vector<Row> rows;
  if (which == ContactSet::Pairs) {
    sim.for_each_contact([&](const Simulation::ContactView& c) {
      const Vec3 d = p.x[c.i] - p.x[c.j];
      const Vec3 n = d / d.norm();  // the kernel's normal: from j (higher id) to i
      const double fn = sim.normal_force(c);  // F = F_n n + F_t (F_t may hold LAMMPS's small normal part)
      rows.push_back({p.id[c.i] + 1, p.id[c.j] + 1, -1, fn, c.force - fn * n, c.sliding, c.history, c.overlap});
    });
  } else {
    sim.for_each_wall_contact_detail([&](const Simulation::WallContactDetail& c) {
      Vec3 n = Vec3::Zero();
      n[c.wall / 2] = c.wall % 2 == 0 ? 1.0 : -1.0;
      rows.push_back({p.id[c.i] + 1, 0, c.wall, c.fn, c.force - c.fn * n, c.sliding, c.history, c.overlap});
    });
  }
  std::sort(rows.begin(), rows.end(), [](const Row& u, const Row& v) {
    return u.a != v.a ? u.a < v.a : u.b != v.b ? u.b < v.b : u.wall < v.wall;
  });
  DumpFrame f;
  f.timestep = sim.step_count;
  for (int k = 0; k < 6; ++k) f.box[k] = sim.wall_pos[k];
  f.columns = {which == ContactSet::Pairs ? "id1" : "id", which == ContactSet::Pairs ? "id2" : "wall", "fn", "ftx", "fty", "ftz",
               "sliding", "hx", "hy", "hz", "overlap"};
  for (const Row& r : rows)
    f.rows.push_back({(double)r.a, which == ContactSet::Pairs ? (double)r.b : (double)r.wall, r.fn, r.ft[0], r.ft[1], r.ft[2],
                      r.sliding ? 1.0 : 0.0, r.h[0], r.h[1], r.h[2], r.U});
  return f;
}

void write_contact_dump(const Simulation& sim, const std::string& path, bool append, ContactSet which, bool last_step) {
  DumpFrame f;
  try {
    f = contact_frame(sim, which, last_step);
  } catch (const InputError& e) {
    throw InputError(path + ": " + e.what());
  }
  fmt::memory_buffer b;
  auto out = std::back_inserter(b);
  fmt::format_to(out, "ITEM: TIMESTEP\n{}\nITEM: NUMBER OF ENTRIES\n{}\nITEM: BOX BOUNDS ff ff ff\n", f.timestep, f.rows.size());
  for (int a = 0; a < 3; ++a) fmt::format_to(out, "{:.17g} {:.17g}\n", f.box[2 * a], f.box[2 * a + 1]);
  fmt::format_to(out, "ITEM: ENTRIES");
  for (const auto& c : f.columns) fmt::format_to(out, " {}", c);
  fmt::format_to(out, "\n");
  for (const auto& r : f.rows) {
    fmt::format_to(out, "{} {}", (uint64_t)r[0], (uint64_t)r[1]);
    for (size_t k = 2; k < r.size(); ++k) {
      if (k == 6) fmt::format_to(out, " {}", (int)r[k]);
      else fmt::format_to(out, " {:.17g}", r[k]);
    }
    fmt::format_to(out, "\n");
  }
  write_frame(path, b, append, "contact dump");
}

size_t DumpFrame::column(const std::string& name) const {
  for (size_t k = 0; k < columns.size(); ++k)
    if (columns[k] == name) return k;
  throw InputError("dump frame at step " + std::to_string(timestep) + " has no column '" + name + "'");
}

std::vector<DumpFrame> read_lammps_dump(const std::string& path) {
  Parser ps{path};
  std::ifstream in(path);
  if (!in) ps.fail("cannot open LAMMPS dump");
  std::vector<DumpFrame> frames;
  std::string line;
  auto next = [&](std::string& l) {
    if (!std::getline(in, l)) return false;
    ++ps.line_no;
    return true;
  };
  while (next(line)) {
    if (tokens(line).empty()) continue;
    if (line != "ITEM: TIMESTEP") ps.fail("expected 'ITEM: TIMESTEP'");
    DumpFrame f;
    if (!next(line)) ps.fail("truncated frame");
    f.timestep = (uint64_t)ps.integer(tokens(line).at(0));
    if (!next(line) || (line != "ITEM: NUMBER OF ATOMS" && line != "ITEM: NUMBER OF ENTRIES")) ps.fail("expected the number of rows");
    if (!next(line)) ps.fail("truncated frame");
    const long long m = ps.integer(tokens(line).at(0));
    if (!next(line) || line.rfind("ITEM: BOX BOUNDS", 0) != 0) ps.fail("expected 'ITEM: BOX BOUNDS'");
    for (int a = 0; a < 3; ++a) {
      if (!next(line)) ps.fail("truncated box");
      const auto t = tokens(line);
      if (t.size() < 2) ps.fail("box bounds need lo hi");
      f.box[2 * a] = ps.real(t[0]);
      f.box[2 * a + 1] = ps.real(t[1]);
    }
    if (!next(line) || (line.rfind("ITEM: ATOMS", 0) != 0 && line.rfind("ITEM: ENTRIES", 0) != 0)) ps.fail("expected the column names");
    const auto t = tokens(line);
    f.columns.assign(t.begin() + 2, t.end());
    for (long long r = 0; r < m; ++r) {
      if (!next(line)) ps.fail(fmt::format("expected {} rows, found {}", m, r));
      const auto c = tokens(line);
      if (c.size() != f.columns.size()) ps.fail("row has " + std::to_string(c.size()) + " values, expected " + std::to_string(f.columns.size()));
      std::vector<double> row;
      for (const auto& v : c) row.push_back(ps.real(v));
      f.rows.push_back(std::move(row));
    }
    frames.push_back(std::move(f));
  }
  return frames;
}

}  // namespace cp
