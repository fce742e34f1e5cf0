// Basic value types shared by the whole solver.
#pragma once
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <memory>
#include <type_traits>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace cp {

using Vec3 = Eigen::Vector3d;

// A std::vector whose resize() leaves new elements of trivial types unset: the neighbour build sizes its per-pair
// arrays on one thread and each thread then writes its own block's part, so no thread waits while one writes
// them all, and each block's lines are first written by the thread that works on them (bench/README.md).
template <class T>
struct UninitAlloc : std::allocator<T> {
  template <class U> struct rebind { using other = UninitAlloc<U>; };
  UninitAlloc() = default;
  template <class U> UninitAlloc(const UninitAlloc<U>&) noexcept {}
  template <class U> void construct(U* q) noexcept(std::is_nothrow_default_constructible_v<U>) { ::new ((void*)q) U; }
  template <class U, class... A> void construct(U* q, A&&... a) { ::new ((void*)q) U(std::forward<A>(a)...); }
};
template <class T>
using RawVector = std::vector<T, UninitAlloc<T>>;

// Error raised for bad user input (config keys, values, unreadable files). The CLI maps it to exit code 2
// with a one-line message "file: key: what".
struct InputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

inline constexpr double kPi = 3.14159265358979323846;

}  // namespace cp
