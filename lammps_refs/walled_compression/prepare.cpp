// crushprobe_walled_prepare: the crushprobe half of lammps_refs/walled_compression (run by regenerate.sh).
//   crushprobe_walled_prepare <data file>   prepares the specimen (verification/walled.hpp), writes it as a LAMMPS
//                                           data file and prints the '#' metadata lines of ref.txt and the
//                                           LAMMPS variables (-var ...) of the compression.
//   crushprobe_walled_prepare --run <seed>  runs crushprobe's compression for one seed, prints the rows.
#include <cstdio>
#include <cstring>
#include <string>

#include "verification/walled.hpp"

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s <data file> | --run <seed>\n", argv[0]);
    return 2;
  }
  cp::Simulation s = cpw::prepare();
  if (std::strcmp(argv[1], "--run") == 0 && argc > 2) {
    const int seed = std::stoi(argv[2]);
    for (const auto& r : cpw::compress(s, seed))
      std::printf("%d %.17g %.17g %.17g %.17g %.17g %.17g %.17g\n", seed, r.step, r.strain, r.sz, r.sx, r.sy, r.porosity, r.z);
    return 0;
  }
  cp::write_lammps_data(s, argv[1]);
  const auto c = cpw::checksum(s);
  s.compute_forces();  // contacts of the prepared state (measure() reports the last evaluation)
  const cp::State st = s.measure();
  std::printf("# checksum");
  for (double v : c) std::printf(" %.17g", v);
  std::printf("\n# prepared_state %.17g %.17g %.17g %.17g %.17g\n", st.stress[0], st.stress[1], st.stress[2], st.porosity,
              st.coordination);
  const uint64_t n = cpw::steps_total(s);
  std::printf("# run %.17g %.17g %.17g %llu %llu %d\n", cpw::kRate, cpw::kPerturb, cpw::kMu,
              (unsigned long long)((n / cpw::kLevels) * cpw::kLevels), (unsigned long long)(n / cpw::kLevels), cpw::kSeeds);
  const auto wp = s.wall_params(0);
  const cp::Material& m = s.materials[0];
  // LAMMPS variables, one "name value" per line (regenerate.sh turns them into -var options).
  std::printf("VAR dt %.17g\nVAR rate %.17g\nVAR nsteps %llu\nVAR every %llu\nVAR E %.17g\nVAR nu %.17g\nVAR mu %.17g\n"
              "VAR knw %.17g\nVAR ktw %.17g\nVAR skin %.17g\nVAR perturb %.17g\nVAR nseeds %d\n",
              s.dt, cpw::kRate, (unsigned long long)((n / cpw::kLevels) * cpw::kLevels), (unsigned long long)(n / cpw::kLevels),
              m.E(), m.nu, m.mu, 4.0 / 3.0 * wp.Estar, 8.0 * wp.Gstar, s.skin(), cpw::kPerturb, cpw::kSeeds);
  return 0;
}
