# Google Benchmark micro-benchmarks of the hot loop (not tests): build/bench/bench_step
add_executable(bench_step bench_step.cpp)
target_link_libraries(bench_step PRIVATE crushprobe_core benchmark::benchmark)

# The cache-line round trip between two CPUs: which phase of a shared VM a benchmark ran in (bench/README.md)
find_package(Threads REQUIRED)
add_executable(line_round_trip line_round_trip.cpp)
target_link_libraries(line_round_trip PRIVATE Threads::Threads)
