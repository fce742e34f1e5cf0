#include "app/sections.hpp"

#include "solver/contact/registry.hpp"
#include "solver/stability.hpp"

namespace cp::sections {

using namespace schema;

namespace {
std::vector<std::string> law_keys() {
  std::vector<std::string> v;
  for (const ContactLawRow& r : contact_laws()) v.emplace_back(r.key);
  return v;
}
// Plausible ranges: values outside are accepted with a warning (e.g. G = 3.0 where GPa was meant).
const Range kModulus = between(1e6, 1e12);    // grain and wall shear moduli [Pa]
const Range kPressure = between(1.0, 1e10);   // confinement and path stresses [Pa]
const Range kStrength = between(1e6, 1e11);   // grain strengths [Pa]
const Range kLength = between(1e-7, 1.0);     // grain-scale lengths [m]
}  // namespace

Section<SpecimenSpec> specimen() {
  Section<SpecimenSpec> s{"specimen", "a generated specimen (paper §4.1)"};
  s.rows = {
      {"preset", "", any(), "tiny (300 grains, tests) | small 4389 | mid 10397 | large 35083 (paper Table 2) | custom",
       field(&SpecimenSpec::preset), {"tiny", "small", "mid", "large", "custom"}},
      {"grains", "", capped(ge(1), 1e6), "number of grains (with preset = \"custom\" only; the cap: memory and days of run)", field(&SpecimenSpec::n_grains), {}, {}, false, true,
       "the preset's"},
      {"seed", "", ge(0), "seed of every random stream (placement, sizes, strengths, split orientations)", field(&SpecimenSpec::seed)},
      {"initial_solid_fraction", "-", between(0, 0.5, true, true), "solid fraction of the loose random placement box",
       field(&SpecimenSpec::initial_solid_fraction)},
      {"grading", "m, -", any(), "grain size distribution: [diameter, mass fraction passing] rows, passing from 0 to 1",
       field(&SpecimenSpec::grading)},
  };
  s.check = [](SpecimenSpec& sp, Document& d, const std::string& path) {
    if (sp.preset == "custom") {
      if (!d.has(path + ".grains")) d.fail(path + ".preset", "preset = \"custom\" needs " + path + ".grains");
      return;
    }
    if (d.has(path + ".grains"))
      d.fail(path + ".grains", "only with " + path + ".preset = \"custom\" (the preset '" + sp.preset + "' has " +
                                   std::to_string(preset_grains(sp.preset)) + " grains)");
    sp.n_grains = preset_grains(sp.preset);
  };
  return s;
}

Section<Material> material() {
  Section<Material> s{"material", "the grains (paper §4.1; Table 1 unknown: calibrated, verification/calibration/)"};
  s.rows = {
      {"G", "Pa", capped(gt(0), 1e13), "shear modulus of the grains (the cap: 20x diamond)", field(&Material::G), {}, kModulus},
      {"nu", "-", between(-1, 0.5, true, true), "Poisson ratio", field(&Material::nu)},
      {"mu", "-", ge(0), "contact friction coefficient (calibrated with sigma_lim0 and var to Table 2)", field(&Material::mu), {},
       between(0, 10)},
      {"density", "kg/m3", capped(gt(0), 1e5), "grain density", field(&Material::density), {}, between(100, 30000)},
  };
  return s;
}

Section<WallMaterial> walls() {
  Section<WallMaterial> s{"walls", "the six rigid walls: rigid (G = 0) and smooth by default, paper §4.1"};
  s.rows = {
      {"G", "Pa", capped(ge(0), 1e13), "shear modulus of the walls (0: rigid)", field(&WallMaterial::G)},
      {"nu", "-", between(-1, 0.5, true, true), "Poisson ratio of the walls", field(&WallMaterial::nu)},
      {"mu", "-", ge(0), "wall friction (the smaller of grain and wall friction acts)", field(&WallMaterial::mu)},
  };
  s.check = [](WallMaterial& w, Document& d, const std::string& path) {
    if (w.G > 0 && !kModulus.contains(w.G))
      d.warn(path + ".G", format_number(w.G) + " Pa is outside the plausible range " + kModulus.text() + " Pa (a unit slip?)");
  };
  return s;
}

Section<SolverParams> solver() {
  Section<SolverParams> s{"solver", "time integration, damping, servo"};
  s.rows = {
      {"damping", "-", between(0, 1, false, true), "Cundall local damping coefficient (paper §4.5)", field(&SolverParams::damping)},
      // The stable range (solver/stability.hpp): 1.0, the old maximum, gave NaN positions (issue 15).
      {"dt_safety", "-", between(0, kDtSafetyMax, true, false),
       "time step as a fraction of the smallest grain's Rayleigh time (the bound: central differences of Hertz contacts, "
       "solver/stability.hpp)",
       field(&SolverParams::dt_safety)},
      {"density_scale", "-", capped(ge(1e-6), 1e12), "mass scaling factor (quasi-static speed-up; written into every output)",
       field(&SolverParams::density_scale)},
      {"skin", "m", capped(ge(0), 0.1), "Verlet skin of the neighbour lists (0: 0.2 x the smallest radius of the original grains, generation 0; it changes no result, only speed)", field(&SolverParams::skin)},
      {"servo_alpha", "-", gt(0), "servo relaxation factor (PFC)", field(&SolverParams::servo_alpha)},
      {"servo_max_rate", "1/s", gt(0), "cap of the servo wall speed, as a strain rate", field(&SolverParams::servo_max_rate)},
      {"sort_interval", "builds", ge(0), "spatial sort every N neighbour builds (speed only; 0 = off)",
       field(&SolverParams::sort_interval)},
  };
  return s;
}

Section<SolverParams> contact() {
  Section<SolverParams> s{"contact", "the contact law: a row of solver/contact/registry.cpp"};
  s.rows = {
      {"law", "", any(), "hertz_mindlin: paper eqs 3-4 (PFC); lammps_mindlin[_force]: LAMMPS GRANULAR conventions",
       field(&SolverParams::contact_law), law_keys()},
  };
  return s;
}

Section<ConfinementSpec> confinement() {
  Section<ConfinementSpec> s{"confinement", "isotropic confinement of a generated specimen"};
  s.rows = {
      {"pressure", "Pa", capped(gt(0), 1e11), "isotropic confinement", field(&ConfinementSpec::pressure), {}, kPressure},
      {"friction", "-", ge(0), "grain friction while compacting (0: a dense specimen)", field(&ConfinementSpec::friction)},
      {"max_steps", "steps", ge(1), "limit of each stage", field(&ConfinementSpec::max_steps)},
      {"max_rate", "1/s", gt(0), "servo speed cap while compacting", field(&ConfinementSpec::max_rate)},
      {"compaction_ufr", "-", gt(0), "the compaction ends at this unbalanced-force ratio", field(&ConfinementSpec::compaction_ufr)},
      {"hold_ufr", "-", gt(0), "the hold at the material friction ends at this unbalanced-force ratio",
       field(&ConfinementSpec::hold_ufr)},
      {"approach", "-", between(0, 1, true, false), "compaction aims at this fraction of the pressure; the hold ramps the rest",
       field(&ConfinementSpec::approach)},
      {"ramp_steps", "steps", ge(0), "the hold's servo ramp to the pressure", field(&ConfinementSpec::ramp_steps)},
      {"stress_tol", "-", gt(0), "|s - pressure| / pressure on each axis at the end of the hold", field(&ConfinementSpec::stress_tol)},
  };
  return s;
}

Section<CrushingSpec> crushing() {
  Section<CrushingSpec> s{"crushing", "grain crushing, paper §2.1-2.3 (the section enables it)"};
  auto prm = [](auto m) { return [m](CrushingSpec& c) -> Ref { return &(c.params.*m); }; };
  auto grd = [](auto m) { return [m](CrushingSpec& c) -> Ref { return &(c.grading.*m); }; };
  std::vector<std::string> splits = split_names();
  s.rows = {
      {"enabled", "", any(), "grains break (false: the section is read but off)", field(&CrushingSpec::enabled), {}, {}, false, false,
       "true"},
      {"sigma_lim0", "Pa", capped(gt(0), 1e12), "mean strength at d0 (eq 2)", prm(&CrushParams::sigma_lim0), {}, kStrength},
      {"d0", "m", capped(gt(0), 1), "reference diameter of eq 2", prm(&CrushParams::d0), {}, kLength},
      {"m", "-", gt(0), "size-effect modulus of eq 2", prm(&CrushParams::m)},
      {"var", "-", ge(0), "coefficient of variation of the strength draws", prm(&CrushParams::var)},
      {"truncation", "-", ge(0), "strength draws within +-truncation standard deviations (0: only positive draws)",
       prm(&CrushParams::truncation)},
      {"min_diameter", "m", ge(0), "comminution limit: finer grains never break", prm(&CrushParams::min_diameter)},
      {"split", "", any(), "split pattern (solver/crushing/splits.cpp)", prm(&CrushParams::split), splits},
      {"orientation", "", any(), "orientation of the split pattern", prm(&CrushParams::orientation), {"global", "random"}},
      {"fragment_inset", "-", between(0, 0.5, false, true), "fragments scaled by 1 - inset about the mother's centre: a gap inset R from its "
       "surface, so no inherited contact overlaps (0: inscribed tangent spheres, paper §2.3)", prm(&CrushParams::fragment_inset)},
      {"check_interval", "steps", ge(1), "steps between criterion checks", prm(&CrushParams::check_interval)},
      {"walls_crush", "", any(), "grain-wall contacts can break grains", prm(&CrushParams::walls_crush)},
      {"fragment_mass_scaling", "", any(), "fragments keep the time step of the smallest original grain",
       field(&CrushingSpec::fragment_mass_scaling)},
      {"fractal_D", "-", between(0, 3, true, true), "fractal dimension of the limiting grading (I_G, paper eq 11)",
       grd(&GradingParams::fractal_D)},
      {"grading_d_max", "m", any(), "top size of the I_G areas and of the limiting grading (<= 0: the largest grain)",
       grd(&GradingParams::d_max)},
      {"grading_d_min", "m", ge(0), "lower bound of the I_G areas", grd(&GradingParams::d_min)},
      {"redraw_strengths", "", any(), "from a checkpoint: draw every grain's strength anew (else the state's are kept)",
       field(&CrushingSpec::redraw_strengths)},
  };
  s.check = [](CrushingSpec& c, Document& d, const std::string& path) {
    if (!d.has(path + ".enabled")) c.enabled = true;  // the section is present
    if (c.params.truncation > 0 && c.params.truncation < 0.5)
      d.fail(path + ".truncation", "must be 0 (off) or >= 0.5 standard deviations (got " + format_number(c.params.truncation) + ")");
    // The I_G areas integrate from d_min to d_max: an empty interval gives 0/0.
    const double lo = c.grading.d_min, hi = c.grading.d_max;
    if (hi > 0 && !(lo < hi))
      d.fail(path + ".grading_d_min", "must be < " + path + ".grading_d_max (" + format_number(hi) +
                                          (d.line(path + ".grading_d_max") ? ", line " + std::to_string(d.line(path + ".grading_d_max")) : ", its default") +
                                          "; got " + format_number(lo) + ")");
  };
  return s;
}

Section<OedometerSpec> oedometer() {
  Section<OedometerSpec> s{"oedometer", "paper Fig. 5b: lateral walls fixed, sigma_z loaded to each point"};
  s.rows = {
      {"points", "Pa", capped(gt(0), 1e11), "sigma_z of the points A, B, ... (paper: 31.5e6, 50e6, 31.5e6 = A, B, C)",
       field(&OedometerSpec::points)},
      {"rate", "1/s", gt(0), "axial strain rate of the legs", field(&OedometerSpec::rate)},
      {"hold_ufr", "-", gt(0), "each point is held to this unbalanced-force ratio ...", field(&OedometerSpec::hold_ufr)},
      {"hold_stress_tol", "-", gt(0), "... with sigma_z within this fraction of the point", field(&OedometerSpec::hold_stress_tol)},
      {"quiet_steps", "steps", ge(0), "... and, with crushing, until no grain has broken for this many steps",
       field(&OedometerSpec::quiet_steps)},
      {"avalanche_factor", "-", gt(1), "a crushing runaway (N above this x the initial count) stops the path",
       field(&OedometerSpec::avalanche_factor)},
      {"max_steps", "steps", ge(1), "limit of each leg and hold", field(&OedometerSpec::max_steps)},
      {"probe_at", "", any(), "an envelope job: the point probed (A, B, ...)", field(&OedometerSpec::probe_at)},
  };
  s.check = [](OedometerSpec& o, Document& d, const std::string& path) {
    // Points are named A..Z (point_A.h5, Table-2 rows, calibration targets "A.events").
    if (o.points.size() > 26) d.fail(path + ".points", "at most 26 points, named A..Z (got " + std::to_string(o.points.size()) + ")");
    o.names = OedometerSpec::point_names(o.points.size());
    if (std::find(o.names.begin(), o.names.end(), o.probe_at) == o.names.end())
      d.fail(path + ".probe_at", "must name one of the points A.." + o.names.back() + " (got '" + o.probe_at + "')");
    for (double p : o.points)
      if (!kPressure.contains(p)) d.warn(path + ".points", format_number(p) + " Pa is outside the plausible range " + kPressure.text() + " Pa");
  };
  return s;
}

const char* const kPlaneDoc =
    "rendulic: directions alpha in the Rendulic plane (probe.convention, paper eq 9); deviatoric: true-triaxial probes at fixed "
    "p, directions the Lode angle theta (0 axial z compression = Rendulic 125.26, 120 x, 240 y compression; probes/deviatoric.hpp)";

void refuse_convention_off_rendulic(const Document& d, const std::string& plane, const std::string& plane_key) {
  if (plane == "deviatoric" && d.has("probe.convention"))
    d.fail("probe.convention", "applies to the Rendulic plane only: " + plane_key + " = \"deviatoric\" (line " +
                                   std::to_string(d.line(plane_key)) + ") takes Lode angles theta");
}

Section<EnvelopeSpec> envelope() {
  Section<EnvelopeSpec> s{"envelope", "a response envelope (paper §3.1): regular directions + extra ones"};
  s.rows = {
      {"plane", "", any(), kPlaneDoc, field(&EnvelopeSpec::plane), kPlanes},
      {"directions", "", capped(ge(1), 3600), "regular directions over 360 deg (the cap: 0.1 deg apart)", field(&EnvelopeSpec::directions)},
      {"first_deg", "deg", any(), "the first regular direction", field(&EnvelopeSpec::first_deg)},
      {"extra_deg", "deg", any(), "further directions (125.26 = DC: dsz = -2 dsx, where plastic strains peak; none by default in the "
                                  "deviatoric plane, where DC is theta = 0)",
       field(&EnvelopeSpec::extra_deg), {}, {}, true},
  };
  // DC is a Rendulic angle: in the deviatoric plane it is theta = 0, a regular direction, so no extra one by default.
  s.check = [](EnvelopeSpec& e, Document& d, const std::string& path) {
    if (e.plane == "deviatoric" && !d.has(path + ".extra_deg")) e.extra_deg.clear();
  };
  return s;
}

Section<ProbeSpec> probe() {
  Section<ProbeSpec> s{"probe", "one stress probe (paper §3.1, eqs 8-10)"};
  s.rows = {
      {"magnitude", "-", capped(gt(0), 1e11), "|ds|, as a fraction of magnitude_of (< 1), or in Pa for \"absolute\"", field(&ProbeSpec::magnitude)},
      {"magnitude_of", "", any(), "sigma1: of sigma_1 (Table 4); p: of the mean stress (§3.1); absolute: in Pa",
       field(&ProbeSpec::magnitude_of), {"absolute", "p", "sigma1"}},
      {"convention", "", any(), "rendulic: alpha = atan(dsz/dsr), dsr = sqrt(2) dsx (eq 9); xz: Figs 18-21 captions",
       field(&ProbeSpec::convention), {"rendulic", "xz"}},
      {"ramp_steps", "steps", ge(1), "servo ramp of the stresses", field(&ProbeSpec::ramp_steps)},
      {"max_hold_steps", "steps", ge(1), "limit of the hold to equilibrium", field(&ProbeSpec::max_hold_steps)},
      {"stress_tol", "-", gt(0), "equilibrium: stress error relative to |ds|", field(&ProbeSpec::stress_tol)},
      {"ufr_tol", "-", gt(0), "equilibrium: unbalanced-force ratio", field(&ProbeSpec::ufr_tol)},
      {"strain_rate_tol", "-", gt(0), "equilibrium: strain change per check relative to the probe's strain",
       field(&ProbeSpec::strain_rate_tol)},
      {"check_interval", "steps", ge(1), "steps between equilibrium checks", field(&ProbeSpec::check_interval)},
      {"energy_ledger", "", any(), "energy balance of every probe (boundary work, stored, kinetic, sliding, damping, crushing, "
       "closure: solver/energy.hpp); observes only, the probes are bit-identical either way", field(&ProbeSpec::energy_ledger)},
      {"avalanche_fraction", "-", between(0.0, 1.0), "> 0: a probe's hold stops (not equilibrated) once its crushing events exceed "
       "this fraction of the grains (a crushing runaway, cut short; the tables flag > 1 % either way); 0: off",
       field(&ProbeSpec::avalanche_fraction)},
      {"max_strain", "-", between(0.0, 1.0), "> 0: a probe's hold stops (not equilibrated) once its strain |de| exceeds this (a "
       "state at failure flowing under the probe, cut short); 0: off", field(&ProbeSpec::max_strain)},
  };
  // A relative probe of |ds| >= the stress it is a fraction of would pull an unloading probe into tension.
  s.check = [](ProbeSpec& p, Document& d, const std::string& path) {
    if (p.magnitude_of != "absolute" && !(p.magnitude < 1)) {
      const int l = d.line(path + ".magnitude_of");
      d.fail(path + ".magnitude", "must be < 1 with " + path + ".magnitude_of = \"" + p.magnitude_of + "\" (" +
                                      (l ? "line " + std::to_string(l) : "its default") + "): a fraction of the stress (got " +
                                      format_number(p.magnitude) + ")");
    }
  };
  return s;
}

bool applies_over_state(const std::string& key) {
  for (const char* s : {"solver.", "contact.", "material.", "walls."})
    if (key.rfind(s, 0) == 0) return true;
  return false;
}

}  // namespace cp::sections
