# sim_bench: control-step throughput of the Bullet G1 (g1sim). Run with
#   sim_bench --benchmark_format=json --benchmark_out=sim_bench.json
# benchmarks/ is configured before examples/, so g1sim is referenced by name (resolved at generate time).
find_package(benchmark REQUIRED)
add_executable(sim_bench sim_bench.cpp)
target_link_libraries(sim_bench PRIVATE g1sim benchmark::benchmark_main unirelo_warnings_relaxed)

# Fixed 25 + 100 control-step run for callgrind instruction counts (docs/benchmarks.md).
add_executable(sim_step_count sim_step_count.cpp)
target_link_libraries(sim_step_count PRIVATE g1sim unirelo_warnings_relaxed)
