// The registry of contact laws: a plain table of rows (registry.cpp), one per law. To add a law, write its
// header (the interface in law.hpp), add one row to the table, one analytic test and one LAMMPS reference.
// A row instantiates the pair kernel (pair_kernel.hpp) and the wall evaluation for its law; the solver looks
// the row up by the key `[contact] law` (SolverParams::contact_law) and calls through it.
#pragma once
#include <span>
#include <string>
#include <string_view>

#include "solver/contact/law.hpp"
#include "solver/contact/pair_kernel.hpp"
#include "solver/contact/wall_kernel.hpp"

namespace cp {

using WallEval = void (*)(const WallIn&, const double* prm, double dt, WallOut&);

struct ContactLawRow {
  std::string_view key;      // config key [contact] law = "..."
  std::string_view source;   // what it implements, from which source
  std::string_view history;  // what the 3-vector history of a contact is
  LawParams (*params)(const Material& a, double mu_a, const Material& b, double mu_b);
  LawParams (*wall_params)(const WallConstants&);
  PairKernel kernel[3][2][2];  // [instruction set: 0 baseline, 1 AVX2, 2 AVX-512][one material][update history]
  WallEval wall[2];            // [update history]: one grain-wall contact (tests, outputs)
  WallKernel wall_loop[3][2];  // [instruction set][update history]: the solver's wall loop (wall_kernel.hpp)
  double (*normal_force)(double U, double Rstar, const double* prm);
  // The energy ledger's copies (solver/energy.hpp; history updated): they also store the per-contact energies.
  PairKernel energy_kernel[3][2];  // [instruction set][one material]
  WallKernel energy_wall_loop[3];  // [instruction set]
};

std::span<const ContactLawRow> contact_laws();
// The row of `key`; throws InputError("must be one of ...") for an unknown key.
const ContactLawRow& contact_law(std::string_view key);
std::string contact_law_keys();  // "a, b, c"

}  // namespace cp
