# unirelo_rl: the reference trainer (PPO + three gated AMP discriminators, TCG reward via the library
# pipeline, TPP initialization) on libtorch (CPU), and the `unirelo` program (train/resume/export/
# plot/eval). Torch is included by the learner's rooms (modules, ppo, amp, trainer, evaluate,
# trainer_io) and export.cpp only (slow TUs).
find_package(Torch REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 CONFIG QUIET)
find_package(nlohmann_json REQUIRED)
# Data-parallel training over MPI (docs/scaling.md): on by default when CMake finds MPI. Only MPI's
# C API is used (from C++: the CXX component without the deprecated C++ bindings).
set(MPI_CXX_SKIP_MPICXX ON)
find_package(MPI COMPONENTS CXX QUIET)
option(UNIRELO_WITH_MPI "Build the trainer's MPI communicator (mpirun -np K unirelo train)" ${MPI_CXX_FOUND})
if(UNIRELO_WITH_MPI AND NOT MPI_CXX_FOUND)
  message(FATAL_ERROR "UNIRELO_WITH_MPI is ON but CMake found no MPI (Debian: libopenmpi-dev openmpi-bin)")
endif()

add_library(unirelo_rl STATIC
  src/config.cpp
  src/config_registry.cpp
  src/checkpoint.cpp
  src/cli_checks.cpp
  src/modules.cpp
  src/ppo.cpp
  src/amp.cpp
  src/amp_separation.cpp
  src/start_policy.cpp
  src/trainer.cpp
  src/episodes.cpp
  src/log_row.cpp
  src/sync.cpp
  src/evaluate.cpp
  src/trainer_io.cpp
  src/checkpoint_files.cpp
  src/export.cpp
  src/fake_env.cpp
  src/comm.cpp)
target_include_directories(unirelo_rl PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_compile_features(unirelo_rl PUBLIC cxx_std_17)
target_link_libraries(unirelo_rl PUBLIC unirelo::unirelo nlohmann_json::nlohmann_json unirelo_g1_common
                      PRIVATE ${TORCH_LIBRARIES} yaml-cpp ${CMAKE_DL_LIBS} unirelo_warnings_relaxed)
target_include_directories(unirelo_rl SYSTEM PRIVATE ${TORCH_INCLUDE_DIRS})
target_link_libraries(unirelo_rl INTERFACE ${TORCH_LIBRARIES} yaml-cpp ${CMAKE_DL_LIBS})
if(EXISTS ${PROJECT_SOURCE_DIR}/include/unirelo/pipeline.hpp)
  target_sources(unirelo_rl PRIVATE src/library_reward.cpp)
  target_compile_definitions(unirelo_rl PUBLIC UNIRELO_TRAINER_HAS_PIPELINE=1)
endif()
if(UNIRELO_WITH_MPI)
  target_sources(unirelo_rl PRIVATE src/comm_mpi.cpp)
  target_link_libraries(unirelo_rl PRIVATE MPI::MPI_CXX)
  target_compile_definitions(unirelo_rl PUBLIC UNIRELO_TRAINER_HAS_MPI=1)
endif()
set_target_properties(unirelo_rl PROPERTIES POSITION_INDEPENDENT_CODE ON)

# ONNX export of the actor: the file format lives in examples/common (library unirelo_onnx, shared
# with the evaluator's reader); without libonnx-dev `unirelo export` writes the TorchScript file only.
set(UNIRELO_TRAINER_HAS_ONNX ${UNIRELO_HAS_ONNX_FORMAT})
target_link_libraries(unirelo_rl PRIVATE unirelo_onnx)
target_link_libraries(unirelo_rl INTERFACE unirelo_onnx)

# unirelo_app: backend selection + training driver; with the Bullet G1 backend (sim + motion +
# library reward pipeline) when those parts are configured. Kept apart from unirelo_rl so the
# learner's tests never depend on the other parts' build state (they compile app.cpp fake-only).
add_library(unirelo_app STATIC src/app.cpp src/recipe.cpp src/run_log.cpp)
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
  # scripts/record_walks.sh (own walks as gait references) on the shipped get-up policy: needs
  # `unirelo rollout` (the eval part) and Debian's python3 with numpy.
  find_program(UNIRELO_WALKS_PYTHON python3 PATHS /usr/bin NO_DEFAULT_PATH)
  if(UNIRELO_WALKS_PYTHON AND "eval" IN_LIST UNIRELO_EXAMPLE_PARTS AND UNIRELO_TRAINER_HAS_G1)
    add_test(NAME record_walks_script
             COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/tests/test_record_walks.sh $<TARGET_FILE:unirelo_cli>
                     ${UNIRELO_WALKS_PYTHON} ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/record_walks_test)
    set_tests_properties(record_walks_script PROPERTIES LABELS "trainer;motion" TIMEOUT 300
                         PASS_REGULAR_EXPRESSION "all checks passed")
  endif()
  # scripts/ship_policy.sh (a checkpoint to a shipped policy directory) on the flat get-up run's
  # checkpoint, 1 seed x 1 trial: needs the export and `unirelo eval`, and MuJoCo for sim2sim.
  if("eval" IN_LIST UNIRELO_EXAMPLE_PARTS AND UNIRELO_TRAINER_HAS_G1 AND G1SIM_MUJOCO_LIBRARY)
    add_test(NAME ship_policy_script
             COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/tests/test_ship_policy.sh $<TARGET_FILE:unirelo_cli>
                     ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/ship_policy_test)
    set_tests_properties(ship_policy_script PROPERTIES LABELS "trainer;eval" TIMEOUT 600
                         PASS_REGULAR_EXPRESSION "all checks passed")
  endif()
  # Torch-free unit tests (fast to compile) and the torch-linked trainer tests.
  add_executable(trainer_core_test tests/core_test.cpp)
  target_link_libraries(trainer_core_test PRIVATE unirelo_rl GTest::gtest_main unirelo_warnings_relaxed)
  target_compile_definitions(trainer_core_test PRIVATE UNIRELO_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_test(NAME trainer_core_test COMMAND trainer_core_test)
  add_executable(trainer_aids_test tests/aids_test.cpp tests/gait_reference_test.cpp tests/gait_bc_test.cpp tests/prior_test.cpp tests/ppo_threads_test.cpp)
  target_link_libraries(trainer_aids_test PRIVATE unirelo_rl GTest::gtest_main unirelo_warnings_relaxed)
  target_include_directories(trainer_aids_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
  add_test(NAME trainer_aids_test COMMAND trainer_aids_test)
  add_executable(trainer_train_test tests/train_test.cpp tests/recipe_test.cpp src/app.cpp src/recipe.cpp
               src/run_log.cpp)
  target_link_libraries(trainer_train_test PRIVATE unirelo_rl GTest::gtest_main unirelo_warnings_relaxed)
  target_compile_definitions(trainer_train_test PRIVATE UNIRELO_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                                        UNIRELO_PYTHON3="/usr/bin/python3")
  add_test(NAME trainer_train_test COMMAND trainer_train_test)
  set_tests_properties(trainer_core_test trainer_aids_test trainer_train_test PROPERTIES LABELS "trainer" TIMEOUT 600)
  if(UNIRELO_TRAINER_HAS_G1)  # the trainer's glue to the library on the real Bullet G1 (not the fake env)
    add_executable(trainer_g1_glue_test tests/g1_glue_test.cpp)
    target_link_libraries(trainer_g1_glue_test PRIVATE unirelo_app GTest::gtest_main unirelo_warnings_relaxed)
    target_include_directories(trainer_g1_glue_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
    add_test(NAME trainer_g1_glue_test COMMAND trainer_g1_glue_test)
    set_tests_properties(trainer_g1_glue_test PROPERTIES LABELS "trainer" TIMEOUT 300)
  endif()
  # The communicator's unit tests: one process (serial), and two ranks under mpirun.
  add_executable(trainer_comm_test tests/comm_test.cpp)
  target_link_libraries(trainer_comm_test PRIVATE unirelo_rl GTest::gtest unirelo_warnings_relaxed)
  target_include_directories(trainer_comm_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
  add_test(NAME trainer_comm_test COMMAND trainer_comm_test)
  set_tests_properties(trainer_comm_test PROPERTIES LABELS "trainer" TIMEOUT 120)
  if(UNIRELO_WITH_MPI)
    set(UNIRELO_MPIRUN ${MPIEXEC_EXECUTABLE} --allow-run-as-root --oversubscribe)
    add_test(NAME trainer_comm_mpi_test COMMAND ${UNIRELO_MPIRUN} ${MPIEXEC_NUMPROC_FLAG} 2 $<TARGET_FILE:trainer_comm_test>)
    # The `unirelo` program under mpirun -np 1/2 (fake env exact checks, faults, bad input, G1 smoke).
    add_executable(trainer_mpi_test tests/mpi_test.cpp)
    target_link_libraries(trainer_mpi_test PRIVATE unirelo_app GTest::gtest_main unirelo_warnings_relaxed)
    target_compile_definitions(trainer_mpi_test PRIVATE UNIRELO_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                               UNIRELO_CLI="$<TARGET_FILE:unirelo_cli>" UNIRELO_MPIEXEC="${MPIEXEC_EXECUTABLE}")
    if(UNIRELO_TRAINER_HAS_G1)
      target_compile_definitions(trainer_mpi_test PRIVATE UNIRELO_MPI_TEST_G1=1)
    endif()
    add_dependencies(trainer_mpi_test unirelo_cli)
    add_test(NAME trainer_mpi_test COMMAND trainer_mpi_test)
    set_tests_properties(trainer_comm_mpi_test trainer_mpi_test PROPERTIES LABELS "mpi;trainer" TIMEOUT 900 RUN_SERIAL ON)
  endif()

  # ONNX export parity: ONNX Runtime from the npm registry (onnxruntime-node, CPU), installed from the
  # committed lockfile into the build tree at build time (--ignore-scripts: its install script would
  # fetch GPU binaries; the CPU runtime ships in the package).
  find_program(UNIRELO_NODE node)
  find_program(UNIRELO_NPM_FOR_ONNX npm)
  set(UNIRELO_ONNX_NPM ${CMAKE_CURRENT_BINARY_DIR}/onnx_runtime)
  if(UNIRELO_TRAINER_HAS_ONNX AND UNIRELO_NODE AND UNIRELO_NPM_FOR_ONNX)
    set(_lock ${CMAKE_CURRENT_SOURCE_DIR}/tests/onnx/package-lock.json)
    add_custom_command(
      OUTPUT ${UNIRELO_ONNX_NPM}/node_modules/.unirelo-npm-ci
      COMMAND ${CMAKE_COMMAND} -E make_directory ${UNIRELO_ONNX_NPM}
      COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/tests/onnx/package.json ${_lock} ${UNIRELO_ONNX_NPM}
      COMMAND ${UNIRELO_NPM_FOR_ONNX} ci --ignore-scripts --no-audit --no-fund --prefix ${UNIRELO_ONNX_NPM}
      COMMAND ${CMAKE_COMMAND} -E touch ${UNIRELO_ONNX_NPM}/node_modules/.unirelo-npm-ci
      DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tests/onnx/package.json ${_lock}
      COMMENT "npm ci: onnxruntime-node for the ONNX parity test")
    add_custom_target(unirelo_onnx_runtime ALL DEPENDS ${UNIRELO_ONNX_NPM}/node_modules/.unirelo-npm-ci)
  else()
    set(UNIRELO_NODE "/nonexistent/node")
  endif()
  add_executable(trainer_onnx_test tests/onnx_test.cpp)
  target_link_libraries(trainer_onnx_test PRIVATE unirelo_rl unirelo_onnx GTest::gtest_main unirelo_warnings_relaxed)
  target_include_directories(trainer_onnx_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
  target_compile_definitions(trainer_onnx_test PRIVATE UNIRELO_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                             UNIRELO_NODE="${UNIRELO_NODE}" UNIRELO_ONNX_NODE_MODULES="${UNIRELO_ONNX_NPM}/node_modules")
  target_sources(trainer_onnx_test PRIVATE src/app.cpp src/recipe.cpp src/run_log.cpp)
  add_test(NAME trainer_onnx_test COMMAND trainer_onnx_test)
  set_tests_properties(trainer_onnx_test PROPERTIES LABELS "trainer;onnx" TIMEOUT 300)
endif()

if(UNIRELO_BUILD_BENCHMARKS AND EXISTS ${PROJECT_SOURCE_DIR}/benchmarks/trainer/CMakeLists.txt)
  set(UNIRELO_TRAINER_BENCH_INCLUDE ON)
  include(${PROJECT_SOURCE_DIR}/benchmarks/trainer/CMakeLists.txt)
  unset(UNIRELO_TRAINER_BENCH_INCLUDE)
endif()
