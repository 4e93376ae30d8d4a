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
  src/runner.cpp
  src/sim2sim.cpp
  src/rollout.cpp
  src/recorder.cpp)
target_include_directories(unirelo_eval PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                        PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(unirelo_eval
  PUBLIC unirelo::unirelo nlohmann_json::nlohmann_json
  PRIVATE g1sim unirelo_onnx unirelo_g1_common ${TORCH_LIBRARIES} CLI11::CLI11 TBB::tbb unirelo_warnings_relaxed)
target_compile_features(unirelo_eval PUBLIC cxx_std_17)
# CLI11 is header-only and the header's add_eval_cli_options takes a CLI::App&; callers link CLI11 themselves.

add_executable(unirelo_eval_cli src/main.cpp)
set_target_properties(unirelo_eval_cli PROPERTIES OUTPUT_NAME unirelo_eval)
target_link_libraries(unirelo_eval_cli PRIVATE unirelo_eval CLI11::CLI11 unirelo_warnings_relaxed)

if(UNIRELO_BUILD_TESTS)
  find_package(GTest REQUIRED)
  include(GoogleTest)
  add_executable(eval_test tests/eval_test.cpp tests/sim2sim_test.cpp tests/hardening_test.cpp)
  target_include_directories(eval_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
  target_link_libraries(eval_test PRIVATE unirelo_eval g1sim ${TORCH_LIBRARIES} nlohmann_json::nlohmann_json
                        GTest::gtest GTest::gtest_main unirelo_warnings_relaxed)
  target_compile_definitions(eval_test PRIVATE UNIRELO_EVAL_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
  gtest_discover_tests(eval_test DISCOVERY_TIMEOUT 120
                       PROPERTIES LABELS "eval" TIMEOUT 300
                       WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
endif()

# End-to-end smoke test of the CLI and the plot script (Debian's python3 has matplotlib).
if(UNIRELO_BUILD_TESTS)
  find_program(UNIRELO_EVAL_PYTHON python3 PATHS /usr/bin NO_DEFAULT_PATH)
  set(_eval_smoke_dir ${CMAKE_CURRENT_BINARY_DIR}/smoke_out)
  add_test(NAME eval_cli_smoke
           COMMAND $<TARGET_FILE:unirelo_eval_cli> -p zero -p "Random MLP=untrained" --terrains flat,slope10
                   --postures standing --seeds 1 --trials 2 --horizon 1 --fig9-terrain flat --fig9-posture standing
                   --out ${_eval_smoke_dir})
  set_tests_properties(eval_cli_smoke PROPERTIES LABELS "eval" TIMEOUT 300
                       FAIL_REGULAR_EXPRESSION "error")
  if(UNIRELO_EVAL_PYTHON)
    add_test(NAME eval_plot_script
             COMMAND ${UNIRELO_EVAL_PYTHON} ${PROJECT_SOURCE_DIR}/scripts/plot_eval.py ${_eval_smoke_dir})
    set_tests_properties(eval_plot_script PROPERTIES LABELS "eval" TIMEOUT 120 DEPENDS eval_cli_smoke
                         PASS_REGULAR_EXPRESSION "fig9_trace.csv plotted")
    # The stepping statistics of recorded trials (scripts/rollout_gait.py) on synthetic files.
    add_test(NAME rollout_gait_script
             COMMAND ${UNIRELO_EVAL_PYTHON} ${PROJECT_SOURCE_DIR}/scripts/tests/test_rollout_gait.py)
    set_tests_properties(rollout_gait_script PROPERTIES LABELS "eval;viewer" TIMEOUT 120)
    # Recorded trials as reference clips (scripts/rollout_to_clip.py) on synthetic files.
    add_test(NAME rollout_to_clip_script
             COMMAND ${UNIRELO_EVAL_PYTHON} ${PROJECT_SOURCE_DIR}/scripts/tests/test_rollout_to_clip.py)
    set_tests_properties(rollout_to_clip_script PROPERTIES LABELS "eval;motion" TIMEOUT 120)
  endif()
endif()

# Rollout files (issue 14): format round trip, bad files, and a recorded trial read back.
if(UNIRELO_BUILD_TESTS)
  add_executable(eval_rollout_test tests/rollout_test.cpp)
  target_include_directories(eval_rollout_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
  target_link_libraries(eval_rollout_test PRIVATE unirelo_eval g1sim GTest::gtest GTest::gtest_main
                        unirelo_warnings_relaxed)
  add_test(NAME eval_rollout_test COMMAND eval_rollout_test WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  set_tests_properties(eval_rollout_test PROPERTIES LABELS "eval;viewer" TIMEOUT 300)
endif()
