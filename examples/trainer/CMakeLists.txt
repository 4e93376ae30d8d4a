# unirelo_rl: the reference trainer (PPO + three gated AMP discriminators, TCG reward via the library
# pipeline, TPP initialization) on libtorch (CPU), and the `unirelo` program (train/resume/export/
# plot/eval). Torch is included by the learner's rooms (modules, ppo, amp, trainer, evaluate,
# trainer_io) and export.cpp only (slow TUs).
find_package(Torch REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 CONFIG QUIET)
find_package(nlohmann_json REQUIRED)

add_library(unirelo_rl STATIC
  src/config.cpp
  src/checkpoint.cpp
  src/modules.cpp
  src/ppo.cpp
  src/amp.cpp
  src/start_policy.cpp
  src/trainer.cpp
  src/evaluate.cpp
  src/trainer_io.cpp
  src/export.cpp
  src/fake_env.cpp)
target_include_directories(unirelo_rl PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_compile_features(unirelo_rl PUBLIC cxx_std_17)
target_link_libraries(unirelo_rl PUBLIC unirelo::unirelo nlohmann_json::nlohmann_json
                      PRIVATE ${TORCH_LIBRARIES} yaml-cpp ${CMAKE_DL_LIBS} unirelo_warnings_relaxed)
target_include_directories(unirelo_rl SYSTEM PRIVATE ${TORCH_INCLUDE_DIRS})
target_link_libraries(unirelo_rl INTERFACE ${TORCH_LIBRARIES} yaml-cpp ${CMAKE_DL_LIBS})
if(EXISTS ${PROJECT_SOURCE_DIR}/include/unirelo/pipeline.hpp)
  target_sources(unirelo_rl PRIVATE src/library_reward.cpp)
  target_compile_definitions(unirelo_rl PUBLIC UNIRELO_TRAINER_HAS_PIPELINE=1)
endif()
set_target_properties(unirelo_rl PROPERTIES POSITION_INDEPENDENT_CODE ON)

# unirelo_app: backend selection + training driver; with the Bullet G1 backend (sim + motion +
# library reward pipeline) when those parts are configured. Kept apart from unirelo_rl so the
# learner's tests never depend on the other parts' build state (they compile app.cpp fake-only).
add_library(unirelo_app STATIC src/app.cpp)
target_link_libraries(unirelo_app PUBLIC unirelo_rl PRIVATE unirelo_warnings_relaxed)
set(UNIRELO_TRAINER_HAS_G1 OFF)
if(TARGET g1sim AND TARGET unirelo_motion AND EXISTS ${PROJECT_SOURCE_DIR}/include/unirelo/pipeline.hpp)
  set(UNIRELO_TRAINER_HAS_G1 ON)
  target_sources(unirelo_app PRIVATE src/g1_backend.cpp src/getup_probe.cpp)
  target_include_directories(unirelo_app PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
  target_link_libraries(unirelo_app PUBLIC g1sim unirelo_motion)
  target_compile_definitions(unirelo_app PUBLIC UNIRELO_TRAINER_HAS_G1=1)
endif()

# The program is called `unirelo`; the CMake target needs another name (unirelo is the library).
add_executable(unirelo_cli src/main.cpp)
set_target_properties(unirelo_cli PROPERTIES OUTPUT_NAME unirelo RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
target_link_libraries(unirelo_cli PRIVATE unirelo_app unirelo_warnings_relaxed)
if(TARGET CLI11::CLI11)
  target_link_libraries(unirelo_cli PRIVATE CLI11::CLI11)
endif()
target_compile_definitions(unirelo_cli PRIVATE UNIRELO_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# `unirelo eval` calls the evaluator (examples/eval, configured after this directory, so the target is
# referenced by name and resolved at generate time).
if("eval" IN_LIST UNIRELO_EXAMPLE_PARTS AND EXISTS ${PROJECT_SOURCE_DIR}/examples/eval/CMakeLists.txt
   AND UNIRELO_TRAINER_HAS_G1)
  target_link_libraries(unirelo_cli PRIVATE unirelo_eval)
  target_compile_definitions(unirelo_cli PRIVATE UNIRELO_TRAINER_HAS_EVAL=1)
endif()
# `unirelo view` serves the browser viewer (examples/viewer, configured with the evaluator).
if(("eval" IN_LIST UNIRELO_EXAMPLE_PARTS OR "viewer" IN_LIST UNIRELO_EXAMPLE_PARTS)
   AND EXISTS ${PROJECT_SOURCE_DIR}/examples/viewer/CMakeLists.txt)
  target_link_libraries(unirelo_cli PRIVATE unirelo_viewer)
  target_compile_definitions(unirelo_cli PRIVATE UNIRELO_TRAINER_HAS_VIEWER=1)
endif()

if(UNIRELO_BUILD_TESTS)
  find_package(GTest REQUIRED)
  # Torch-free unit tests (fast to compile) and the torch-linked trainer tests.
  add_executable(trainer_core_test tests/core_test.cpp)
  target_link_libraries(trainer_core_test PRIVATE unirelo_rl GTest::gtest_main unirelo_warnings_relaxed)
  target_compile_definitions(trainer_core_test PRIVATE UNIRELO_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_test(NAME trainer_core_test COMMAND trainer_core_test)
  add_executable(trainer_aids_test tests/aids_test.cpp)
  target_link_libraries(trainer_aids_test PRIVATE unirelo_rl GTest::gtest_main unirelo_warnings_relaxed)
  target_include_directories(trainer_aids_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
  add_test(NAME trainer_aids_test COMMAND trainer_aids_test)
  add_executable(trainer_train_test tests/train_test.cpp src/app.cpp)
  target_link_libraries(trainer_train_test PRIVATE unirelo_rl GTest::gtest_main unirelo_warnings_relaxed)
  target_compile_definitions(trainer_train_test PRIVATE UNIRELO_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                                        UNIRELO_PYTHON3="/usr/bin/python3")
  add_test(NAME trainer_train_test COMMAND trainer_train_test)
  set_tests_properties(trainer_core_test trainer_aids_test trainer_train_test PROPERTIES LABELS "trainer" TIMEOUT 600)
endif()

if(UNIRELO_BUILD_BENCHMARKS AND EXISTS ${PROJECT_SOURCE_DIR}/benchmarks/trainer/CMakeLists.txt)
  set(UNIRELO_TRAINER_BENCH_INCLUDE ON)
  include(${PROJECT_SOURCE_DIR}/benchmarks/trainer/CMakeLists.txt)
  unset(UNIRELO_TRAINER_BENCH_INCLUDE)
endif()
