// The stable range of the explicit time step (central differences of Hertz contacts), shared by the schema
// ([solver] dt_safety) and the checkpoint reader (a state's dt).
#pragma once

namespace cp {

// dt = dt_safety x the Rayleigh time t_R of the smallest grain (solver/simulation.cpp). Central differences are
// stable for dt < 2 / omega of the stiffest contact; Hertz contacts stiffen with the overlap (k ~ sqrt(overlap)), so
// the bound falls as the stress rises, and t_R is only an estimate of it. Measured (issue 15): tiny specimen
// (300 grains, seeds 7, 99, 12345), confined to 1 MPa, then an oedometric leg at 80/s to 50 MPa: non-finite
// positions at dt_safety 0.6 (all three seeds), 0.55 (one) and from 0.9 already in the confinement; at 0.5 finite
// but the porosity at 50 MPa is off by up to 0.016 from that at 0.2-0.4 (which agree within 0.004). The bound
// keeps 0.4, the largest value whose results agree with those at 0.2.
constexpr double kDtSafetyMax = 0.4;

}  // namespace cp
