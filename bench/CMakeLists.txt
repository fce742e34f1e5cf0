# Google Benchmark micro-benchmarks of the hot loop (not tests): build/bench/bench_step
add_executable(bench_step bench_step.cpp)
target_link_libraries(bench_step PRIVATE crushprobe_core benchmark::benchmark)
