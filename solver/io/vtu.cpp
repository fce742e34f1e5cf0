#include "solver/io/vtu.hpp"

#include <algorithm>
#include <numeric>

#include <fmt/format.h>

#include "solver/io/io_util.hpp"
#include "solver/version.hpp"

namespace cp {

namespace {

// One UnstructuredGrid piece in ASCII: points, cells (connectivity, offsets, types), point and cell arrays.
struct VtuPiece {
  std::vector<Vec3> points;
  std::vector<std::vector<int64_t>> cells;
  std::vector<uint8_t> types;
  struct Array { std::string name, type; int comps; std::vector<double> v; };
  std::vector<Array> point_data, cell_data;
  std::string comment;

  void scalar(std::vector<Array>& to, const std::string& n, const std::string& type, std::vector<double> v) {
    to.push_back({n, type, 1, std::move(v)});
  }
  void vector3(std::vector<Array>& to, const std::string& n, const std::vector<Vec3>& v) {
    Array a{n, "Float64", 3, {}};
    for (const Vec3& x : v) a.v.insert(a.v.end(), {x[0], x[1], x[2]});
    to.push_back(std::move(a));
  }

  std::string xml() const {
    fmt::memory_buffer b;
    auto out = std::back_inserter(b);
    fmt::format_to(out, "<?xml version=\"1.0\"?>\n<!-- {} -->\n", comment);
    fmt::format_to(out, "<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n");
    fmt::format_to(out, "<UnstructuredGrid>\n<Piece NumberOfPoints=\"{}\" NumberOfCells=\"{}\">\n", points.size(), cells.size());
    auto array = [&](const Array& a) {
      fmt::format_to(out, "<DataArray type=\"{}\" Name=\"{}\" NumberOfComponents=\"{}\" format=\"ascii\">\n", a.type, a.name, a.comps);
      const bool integer = a.type[0] == 'I' || a.type[0] == 'U';
      for (size_t k = 0; k < a.v.size(); ++k) {
        if (integer) fmt::format_to(out, "{}", (int64_t)a.v[k]);
        else fmt::format_to(out, "{:.17g}", a.v[k]);
        fmt::format_to(out, "{}", (k + 1) % 12 == 0 || k + 1 == a.v.size() ? "\n" : " ");
      }
      fmt::format_to(out, "</DataArray>\n");
    };
    fmt::format_to(out, "<PointData>\n");
    for (const Array& a : point_data) array(a);
    fmt::format_to(out, "</PointData>\n<CellData>\n");
    for (const Array& a : cell_data) array(a);
    fmt::format_to(out, "</CellData>\n<Points>\n");
    Array p{"Points", "Float64", 3, {}};
    for (const Vec3& x : points) p.v.insert(p.v.end(), {x[0], x[1], x[2]});
    array(p);
    fmt::format_to(out, "</Points>\n<Cells>\n");
    Array con{"connectivity", "Int64", 1, {}}, off{"offsets", "Int64", 1, {}}, typ{"types", "UInt8", 1, {}};
    int64_t o = 0;
    for (size_t c = 0; c < cells.size(); ++c) {
      for (int64_t i : cells[c]) con.v.push_back((double)i);
      off.v.push_back((double)(o += (int64_t)cells[c].size()));
      typ.v.push_back(types[c]);
    }
    array(con), array(off), array(typ);
    fmt::format_to(out, "</Cells>\n</Piece>\n</UnstructuredGrid>\n</VTKFile>\n");
    return fmt::to_string(b);
  }
};

constexpr uint8_t kVertex = 1, kLine = 3, kQuad = 9;

std::string header(const Simulation& sim, const char* what) {
  return fmt::format("crushprobe {} {}: step {} time {:.17g} s density_scale {:.17g}", version_string(), what, sim.step_count,
                     sim.time, sim.prm.density_scale);
}

// Memory indices in id order: files list grains by id, so a state written from any memory order (a run resumed
// from a checkpoint, which stores grains in id order, against one whose grains were spatially sorted) is the same file.
std::vector<size_t> id_order(const Particles& p) {
  std::vector<size_t> o(p.size());
  std::iota(o.begin(), o.end(), size_t{0});
  std::sort(o.begin(), o.end(), [&](size_t i, size_t j) { return p.id[i] < p.id[j]; });
  return o;
}
}  // namespace

void write_vtu_particles(const Simulation& sim, const std::string& path, const std::vector<double>& strength_ratio) {
  const Particles& p = sim.p;
  const size_t n = p.size();
  if (!strength_ratio.empty() && strength_ratio.size() != n)
    throw InputError(path + ": strength_ratio has " + std::to_string(strength_ratio.size()) + " values for " + std::to_string(n) + " grains");
  VtuPiece v;
  v.comment = header(sim, "particles");
  const std::vector<size_t> order = id_order(p);
  for (size_t k = 0; k < n; ++k) v.cells.push_back({(int64_t)k}), v.types.push_back(kVertex);
  std::vector<double> id, r, gen, mat, st, ratio;
  std::vector<Vec3> vel, spin, force;
  for (const size_t k : order) {
    v.points.push_back(p.x[k]);
    id.push_back((double)p.id[k]), r.push_back(p.r[k]), gen.push_back(p.gen[k]), mat.push_back(p.mat[k]), st.push_back(p.strength[k]);
    if (!strength_ratio.empty()) ratio.push_back(strength_ratio[k]);
    vel.push_back(p.v[k]), spin.push_back(p.w[k]), force.push_back(p.f[k]);
  }
  v.scalar(v.point_data, "id", "Int64", id);
  v.scalar(v.point_data, "radius", "Float64", r);
  v.scalar(v.point_data, "generation", "Int32", gen);
  v.scalar(v.point_data, "material", "Int32", mat);
  v.scalar(v.point_data, "strength", "Float64", st);
  if (!strength_ratio.empty()) v.scalar(v.point_data, "strength_ratio", "Float64", ratio);
  v.vector3(v.point_data, "velocity", vel);
  v.vector3(v.point_data, "spin", spin);
  v.vector3(v.point_data, "force", force);
  io::write_text_atomic(path, v.xml(), "VTU particle file");
}

void write_vtu_contacts(const Simulation& sim, const std::string& path, bool last_step) {
  if (!sim.forces_current() && !(last_step && sim.contact_lists_valid()))
    throw InputError(path + ": contact output: the grains moved since the last force evaluation (call compute_forces())");
  const Particles& p = sim.p;
  VtuPiece v;
  v.comment = header(sim, "contacts (lines between the centres of grains in contact)");
  const std::vector<size_t> order = id_order(p);
  std::vector<int64_t> point_of(p.size());
  for (size_t q = 0; q < order.size(); ++q) v.points.push_back(p.x[order[q]]), point_of[order[q]] = (int64_t)q;
  struct Line { int64_t a, b; double fn, ft, sliding, overlap; };
  std::vector<Line> lines;
  sim.for_each_contact([&](const Simulation::ContactView& c) {
    const Vec3 d = p.x[c.i] - p.x[c.j];
    const double f = sim.normal_force(c);
    lines.push_back({point_of[c.i], point_of[c.j], f, (c.force - f * d / d.norm()).norm(), c.sliding ? 1.0 : 0.0, c.overlap});
  });
  std::sort(lines.begin(), lines.end(), [](const Line& x, const Line& y) { return x.a != y.a ? x.a < y.a : x.b < y.b; });
  std::vector<double> fn, ft, sl, ov;
  for (const Line& l : lines) {
    v.cells.push_back({l.a, l.b});
    v.types.push_back(kLine);
    fn.push_back(l.fn), ft.push_back(l.ft), sl.push_back(l.sliding), ov.push_back(l.overlap);
  }
  v.scalar(v.cell_data, "fn", "Float64", fn);
  v.scalar(v.cell_data, "ft", "Float64", ft);
  v.scalar(v.cell_data, "sliding", "Int32", sl);
  v.scalar(v.cell_data, "overlap", "Float64", ov);
  io::write_text_atomic(path, v.xml(), "VTU contact file");
}

void write_vtu_walls(const Simulation& sim, const std::string& path) {
  VtuPiece v;
  v.comment = header(sim, "walls (faces of the specimen box)");
  const auto& w = sim.wall_pos;
  for (int c = 0; c < 8; ++c) v.points.push_back(Vec3(w[c & 1], w[2 + ((c >> 1) & 1)], w[4 + ((c >> 2) & 1)]));
  // Corner index c = x + 2 y + 4 z; each wall's quad in counter-clockwise order seen from outside.
  const int64_t quad[6][4] = {{0, 4, 6, 2}, {1, 3, 7, 5}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 2, 3, 1}, {4, 5, 7, 6}};
  std::vector<double> wall, force, stress;
  for (int wl = 0; wl < 6; ++wl) {
    v.cells.push_back({quad[wl][0], quad[wl][1], quad[wl][2], quad[wl][3]});
    v.types.push_back(kQuad);
    wall.push_back(wl), force.push_back(sim.wall_force[wl]), stress.push_back(sim.wall_force[wl] / sim.area(wl / 2));
  }
  v.scalar(v.cell_data, "wall", "Int32", wall);
  v.scalar(v.cell_data, "normal_force", "Float64", force);
  v.scalar(v.cell_data, "stress", "Float64", stress);
  io::write_text_atomic(path, v.xml(), "VTU wall file");
}

void write_vtu_events(const std::vector<CrushEvent>& events, const std::string& path) {
  VtuPiece v;
  v.comment = fmt::format("crushprobe {} crushing events (mother centres, in breakage order)", version_string());
  std::vector<double> order, id, gen, r, f, lim, step;
  for (size_t k = 0; k < events.size(); ++k) {
    const CrushEvent& e = events[k];
    v.points.push_back(e.x);
    v.cells.push_back({(int64_t)k});
    v.types.push_back(kVertex);
    order.push_back((double)(k + 1)), id.push_back((double)e.id), gen.push_back(e.generation), r.push_back(e.radius);
    f.push_back(e.force), lim.push_back(e.limit_force), step.push_back((double)e.step);
  }
  v.scalar(v.point_data, "order", "Int64", order);
  v.scalar(v.point_data, "id", "Int64", id);
  v.scalar(v.point_data, "generation", "Int32", gen);
  v.scalar(v.point_data, "radius", "Float64", r);
  v.scalar(v.point_data, "force", "Float64", f);
  v.scalar(v.point_data, "limit_force", "Float64", lim);
  v.scalar(v.point_data, "step", "Int64", step);
  io::write_text_atomic(path, v.xml(), "VTU event file");
}

void PvdSeries::add(double t, const std::string& file) {
  entries_.emplace_back(t, file);
  write_index();
}

void PvdSeries::assign(std::vector<std::pair<double, std::string>> entries) {
  entries_ = std::move(entries);
  write_index();
}

void PvdSeries::write_index() const {
  std::string s = "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\">\n<Collection>\n";
  for (const auto& [time, f] : entries_) s += fmt::format("<DataSet timestep=\"{:.17g}\" part=\"0\" file=\"{}\"/>\n", time, f);
  s += "</Collection>\n</VTKFile>\n";
  io::write_text_atomic(index_path(), s, "ParaView series");
}

}  // namespace cp
