// Splitting configurations as data: fragments (centre / R, radius / R) of a mother sphere of radius R centred
// at the origin. A new configuration is one row of the table in splits.cpp.
#pragma once
#include <string>
#include <vector>

#include <Eigen/Core>

#include "solver/types.hpp"

namespace cp {

struct Fragment {
  Vec3 x;    // centre relative to the mother's, in units of the mother radius
  double r;  // radius in units of the mother radius
};

struct SplitPattern {
  std::string name;
  std::vector<Fragment> frags;
  double retained_volume() const;  // sum of r^3: the fraction of the mother's volume kept
};

// "14" (Ciantia et al. 2015 / paper Fig 1), "57" (see splits.cpp), "delete". Throws InputError otherwise.
const SplitPattern& split_pattern(const std::string& name);
std::vector<std::string> split_names();

enum class SplitOrientation { Global, Random };
SplitOrientation split_orientation_from_string(const std::string& s);  // "global" | "random"
const char* to_string(SplitOrientation o);

// Rotation applied to a pattern: identity (Global) or a uniform random rotation (Shoemake 1992) drawn from
// counters 3 id, 3 id + 1, 3 id + 2 of stream kStreamSplitOrientation, keyed by the mother id.
Eigen::Quaterniond split_rotation(SplitOrientation o, uint64_t seed, uint64_t mother_id);

}  // namespace cp
