// Basic value types shared by the whole solver.
#pragma once
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <stdexcept>
#include <string>

namespace cp {

using Vec3 = Eigen::Vector3d;

// Error raised for bad user input (config keys, values, unreadable files). The CLI maps it to exit code 2
// with a one-line message "file: key: what".
struct InputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

inline constexpr double kPi = 3.14159265358979323846;

}  // namespace cp
