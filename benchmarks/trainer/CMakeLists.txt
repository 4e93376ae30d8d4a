# trainer_bench: end-to-end training throughput vs pure env stepping, the time split of one
# iteration, and peak memory at 256 envs. Run: trainer_bench --benchmark_format=json
# benchmarks/ is configured before examples/, so unirelo_rl is referenced by name (resolved at generate time).
if(UNIRELO_BUILD_EXAMPLES AND "trainer" IN_LIST UNIRELO_EXAMPLE_PARTS)
  find_package(benchmark REQUIRED)
  add_executable(trainer_bench bench_trainer.cpp)
  target_link_libraries(trainer_bench PRIVATE unirelo_app benchmark::benchmark_main unirelo_warnings_relaxed)
  target_compile_definitions(trainer_bench PRIVATE UNIRELO_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
