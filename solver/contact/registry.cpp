#include "solver/contact/registry.hpp"

#include "solver/contact/hertz_mindlin.hpp"
#include "solver/contact/lammps_mindlin.hpp"

namespace cp {

namespace {
template <class Law, bool kOne, bool kUpdate, bool kEnergy = false>
constexpr PairKernel kernel_of(int isa) {
  return isa == 2 ? &pair_kernel_avx512<Law, kOne, kUpdate, kEnergy>
                  : isa == 1 ? &pair_kernel_avx2<Law, kOne, kUpdate, kEnergy>
                             : &pair_kernel_base<Law, kOne, kUpdate, kEnergy>;
}
template <class Law, bool kUpdate, bool kEnergy = false>
constexpr WallKernel wall_kernel_of(int isa) {
  return isa == 2 ? &wall_kernel_avx512<Law, kUpdate, kEnergy>
                  : isa == 1 ? &wall_kernel_avx2<Law, kUpdate, kEnergy> : &wall_kernel_base<Law, kUpdate, kEnergy>;
}
template <class Law>
constexpr ContactLawRow row(std::string_view key, std::string_view source) {
  constexpr WallEval wall_setup = [](const WallIn& in, const double* prm, double dt, WallOut& o) {
    wall_contact<Law, false>(in, prm, dt, o);
  };
  constexpr WallEval wall_step = [](const WallIn& in, const double* prm, double dt, WallOut& o) {
    wall_contact<Law, true>(in, prm, dt, o);
  };
  ContactLawRow r{key, source, Law::kHistory, &Law::params, &Law::wall_params, {}, {wall_setup, wall_step}, {},
                  &Law::normal_force, {}, {}};
  for (int isa = 0; isa < 3; ++isa) {
    r.wall_loop[isa][0] = wall_kernel_of<Law, false>(isa);
    r.wall_loop[isa][1] = wall_kernel_of<Law, true>(isa);
    r.kernel[isa][0][0] = kernel_of<Law, false, false>(isa);
    r.kernel[isa][0][1] = kernel_of<Law, false, true>(isa);
    r.kernel[isa][1][0] = kernel_of<Law, true, false>(isa);
    r.kernel[isa][1][1] = kernel_of<Law, true, true>(isa);
    r.energy_kernel[isa][0] = kernel_of<Law, false, true, true>(isa);
    r.energy_kernel[isa][1] = kernel_of<Law, true, true, true>(isa);
    r.energy_wall_loop[isa] = wall_kernel_of<Law, true, true>(isa);
  }
  return r;
}

constexpr ContactLawRow kContactLaws[] = {
    row<HertzMindlin>("hertz_mindlin",
                      "Ciantia et al. 2016 eqs 3-4 (PFC hertz): Hertz normal, Mindlin k_s = 8 G* a, incremental shear "
                      "force; contact point at r - U/2"),
    row<LammpsMindlin>("lammps_mindlin",
                       "LAMMPS 29 Sep 2021 pair granular hertz/material + tangential mindlin: displacement history, "
                       "F_t = -k_t(a) h; full radii; LAMMPS frame rotation"),
    row<LammpsMindlinForce>("lammps_mindlin_force",
                            "LAMMPS 29 Sep 2021 pair granular hertz/material + tangential mindlin/force: incremental "
                            "force history; full radii; LAMMPS frame rotation"),
};
}  // namespace

std::span<const ContactLawRow> contact_laws() { return kContactLaws; }

std::string contact_law_keys() {
  std::string s;
  for (const ContactLawRow& r : kContactLaws) s += (s.empty() ? "" : ", ") + std::string(r.key);
  return s;
}

const ContactLawRow& contact_law(std::string_view key) {
  for (const ContactLawRow& r : kContactLaws)
    if (r.key == key) return r;
  throw InputError("must be one of " + contact_law_keys() + " (got '" + std::string(key) + "')");
}

}  // namespace cp
