# Evaluator (issue 5): the paper's two simulation protocols (Tables II and III) and figure CSVs.
# Static library unirelo_eval (public header eval/eval.hpp), executable unirelo_eval, tests (label "eval").
if(NOT TARGET g1sim)
  message(WARNING "examples/eval: target g1sim not found (add 'sim' before 'eval' to UNIRELO_EXAMPLE_PARTS); skipping the evaluator")
  return()
endif()

find_package(Torch REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(TBB REQUIRED)

add_library(unirelo_eval STATIC
  src/eval.cpp
  src/policy.cpp
  src/tables.cpp
  src/cli.cpp
  src/runner.cpp)
target_include_directories(unirelo_eval PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                        PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(unirelo_eval
  PUBLIC unirelo::unirelo
  PRIVATE g1sim ${TORCH_LIBRARIES} CLI11::CLI11 nlohmann_json::nlohmann_json TBB::tbb unirelo_warnings_relaxed)
target_compile_features(unirelo_eval PUBLIC cxx_std_17)
# CLI11 is header-only and the header's add_eval_cli_options takes a CLI::App&; callers link CLI11 themselves.

add_executable(unirelo_eval_cli src/main.cpp)
set_target_properties(unirelo_eval_cli PROPERTIES OUTPUT_NAME unirelo_eval)
target_link_libraries(unirelo_eval_cli PRIVATE unirelo_eval CLI11::CLI11 unirelo_warnings_relaxed)

if(UNIRELO_BUILD_TESTS)
  find_package(GTest REQUIRED)
  include(GoogleTest)
  add_executable(eval_test tests/eval_test.cpp)
  target_include_directories(eval_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
  target_link_libraries(eval_test PRIVATE unirelo_eval g1sim ${TORCH_LIBRARIES} nlohmann_json::nlohmann_json
                        GTest::gtest GTest::gtest_main unirelo_warnings_relaxed)
  gtest_discover_tests(eval_test DISCOVERY_TIMEOUT 120
                       PROPERTIES LABELS "eval" TIMEOUT 300
                       WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
endif()
