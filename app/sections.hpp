// The sections shared by job and campaign files, one per plain spec of solver/ and probes/: their keys, units,
// ranges and docs (app/schema.hpp). A file kind lifts them into its own struct (job_file.cpp, campaign_file.cpp).
#pragma once
#include "app/schema.hpp"
#include "probes/envelope.hpp"
#include "probes/paths.hpp"
#include "solver/crushing/crushing.hpp"
#include "solver/specimen.hpp"

namespace cp::sections {

// Threads of a job, a campaign process or a command line: far beyond any node's cores (4294967297 wrapped to 1).
constexpr int kMaxThreads = 1024;

schema::Section<SpecimenSpec> specimen();
schema::Section<Material> material();
schema::Section<WallMaterial> walls();
schema::Section<SolverParams> solver();
schema::Section<SolverParams> contact();
schema::Section<ConfinementSpec> confinement();
schema::Section<CrushingSpec> crushing();
schema::Section<OedometerSpec> oedometer();
schema::Section<EnvelopeSpec> envelope();
schema::Section<ProbeSpec> probe();

// The plane of the probe directions, one key of envelopes ([envelope] plane) and campaigns ([probe] plane).
extern const char* const kPlaneDoc;
inline const std::vector<std::string> kPlanes = {"rendulic", "deviatoric"};
// A deviatoric plane takes Lode angles: a Rendulic probe.convention would be ignored, so it is refused.
void refuse_convention_off_rendulic(const schema::Document& d, const std::string& plane, const std::string& plane_key);

// The keys of these sections that a file may set over a state read from a checkpoint (state handover,
// app/handover.hpp): solver, contact, material and walls.
bool applies_over_state(const std::string& key);

}  // namespace cp::sections
