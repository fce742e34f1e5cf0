cmake_minimum_required(VERSION 3.20)
project(crushprobe VERSION 0.1.0 LANGUAGES C CXX)

# All build options in one place.
option(CRUSHPROBE_TESTS "Build the GoogleTest suite" ON)
option(CRUSHPROBE_BENCH "Build the Google Benchmark target" ON)
option(CRUSHPROBE_LAMMPS "Build the liblammps in-process comparisons" ON)
option(CRUSHPROBE_MPI "Build MPI campaign support" ON)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
# No -ffast-math: results must be bit-identical and reproducible; contraction off for the same reason.
# -fno-math-errno and -fno-trapping-math change no value (sqrt need not set errno; FP exceptions are never
# trapped) but let the pair loop be vectorised: it computes both sides of its selects. The hot loop is cloned
# for AVX-512 and AVX2 at run time (target_clones), so the portable baseline stays x86-64-v2.
set(CMAKE_CXX_FLAGS_RELEASE "-O3 -march=x86-64-v2 -ffp-contract=off -fno-math-errno -fno-trapping-math")

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(GSL REQUIRED)
find_package(OpenMP REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(CLI11 REQUIRED)
find_package(fmt REQUIRED)
find_package(spdlog REQUIRED)

file(GLOB CORE_SOURCES CONFIGURE_DEPENDS solver/*.cpp solver/*/*.cpp probes/*.cpp)
# The version with its git commit (cmake/version.cmake), regenerated at every build.
set(VERSION_CPP ${CMAKE_BINARY_DIR}/generated/version.cpp)
add_custom_target(crushprobe_version BYPRODUCTS ${VERSION_CPP}
                  COMMAND ${CMAKE_COMMAND} -DSRC=${CMAKE_SOURCE_DIR} -DOUT=${VERSION_CPP} -DVERSION=${PROJECT_VERSION}
                          -P ${CMAKE_SOURCE_DIR}/cmake/version.cmake)
add_library(crushprobe_core STATIC ${CORE_SOURCES} ${VERSION_CPP})
add_dependencies(crushprobe_core crushprobe_version)
target_include_directories(crushprobe_core PUBLIC ${CMAKE_SOURCE_DIR} ${HDF5_INCLUDE_DIRS})
target_link_libraries(crushprobe_core PUBLIC Eigen3::Eigen ${HDF5_C_LIBRARIES} GSL::gsl OpenMP::OpenMP_CXX
                      tomlplusplus::tomlplusplus fmt::fmt)
target_compile_definitions(crushprobe_core PUBLIC CRUSHPROBE_VERSION="${PROJECT_VERSION}"
                           CRUSHPROBE_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

if(CRUSHPROBE_MPI)
  find_package(MPI COMPONENTS CXX)
endif()

# app/: the input files (schema, job and campaign files, state handover) and the jobs, as a library the
# tests link too; main.cpp is the command line.
file(GLOB APP_SOURCES CONFIGURE_DEPENDS app/*.cpp)
list(REMOVE_ITEM APP_SOURCES ${CMAKE_SOURCE_DIR}/app/main.cpp)
add_library(crushprobe_app STATIC ${APP_SOURCES})
find_package(ZLIB REQUIRED)  # CRC-32 of the files listed in run.json (app/output_folder.cpp)
target_link_libraries(crushprobe_app PUBLIC crushprobe_core spdlog::spdlog ZLIB::ZLIB)
add_executable(crushprobe app/main.cpp)
target_link_libraries(crushprobe PRIVATE crushprobe_app CLI11::CLI11)
if(CRUSHPROBE_MPI AND MPI_CXX_FOUND)
  target_link_libraries(crushprobe_app PRIVATE MPI::MPI_CXX)
  target_compile_definitions(crushprobe_app PRIVATE CRUSHPROBE_HAVE_MPI=1)
endif()

if(CRUSHPROBE_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(CRUSHPROBE_BENCH)
  find_package(benchmark QUIET)
  if(benchmark_FOUND)
    add_subdirectory(bench)
  endif()
endif()
