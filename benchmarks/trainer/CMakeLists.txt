# trainer_bench: end-to-end training throughput vs pure env stepping, the time split of one
# iteration, and peak memory at 256 envs. Run: trainer_bench --benchmark_format=json
#
# libtorch's and pkg-config's imported targets are directory-scoped, and benchmarks/ is configured
# before examples/. So when benchmarks/CMakeLists.txt adds this directory we do nothing; the target
# is defined when examples/trainer/CMakeLists.txt include()s this file (UNIRELO_TRAINER_BENCH_INCLUDE).
if(NOT UNIRELO_TRAINER_BENCH_INCLUDE)
  return()
endif()
find_package(benchmark REQUIRED)
add_executable(trainer_bench ${CMAKE_CURRENT_LIST_DIR}/bench_trainer.cpp)
target_link_libraries(trainer_bench PRIVATE unirelo_app benchmark::benchmark_main unirelo_warnings_relaxed)
target_compile_definitions(trainer_bench PRIVATE UNIRELO_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
set_target_properties(trainer_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/benchmarks/trainer)
