# A downstream project that vendors unirelo and uses add_subdirectory: as a subproject unirelo must
# add nothing but its target (no tests, examples or benchmarks).
cmake_minimum_required(VERSION 3.16)
project(unirelo_consumer_subdirectory LANGUAGES CXX)
add_subdirectory(${UNIRELO_SOURCE_DIR} unirelo)
foreach(t unirelo_bench two_tu_link_test g1sim unirelo_rl)
  if(TARGET ${t})
    message(FATAL_ERROR "unirelo as a subproject must not define target ${t}")
  endif()
endforeach()
add_executable(consumer ../main.cpp)
target_link_libraries(consumer PRIVATE unirelo::unirelo)
