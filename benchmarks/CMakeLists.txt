find_package(benchmark REQUIRED)

# Library micro-benchmarks: benchmarks/bench_<module>.cpp, all linked into one executable so a
# single JSON file holds every figure of one run (ratios are then measured on the same machine state).
file(GLOB UNIRELO_LIB_BENCHES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
if(UNIRELO_LIB_BENCHES)
  add_executable(unirelo_bench ${UNIRELO_LIB_BENCHES})
  target_link_libraries(unirelo_bench PRIVATE unirelo::unirelo unirelo_warnings benchmark::benchmark_main)
endif()

if(UNIRELO_BUILD_EXAMPLES)
  foreach(sub IN LISTS UNIRELO_EXAMPLE_PARTS)
    if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${sub}/CMakeLists.txt)
      add_subdirectory(${sub})
    endif()
  endforeach()
endif()
