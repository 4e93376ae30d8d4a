# libFuzzer harnesses for every loader of untrusted files: the checkpoint container and its
# torch-free sections, the trainer config, clip CSVs, the motion manifest, the fallen-pose
# templates, the viewer's rollout files and its URL → file mapping. Built from the loaders' own
# sources (no torch, no Bullet) with clang and -fsanitize=fuzzer,address,undefined; any UB aborts
# (no recovery). Seed corpora: fuzz/corpus/<name>. Configure a separate build with clang: see
# docs/reliability.md and .ci/run.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "UNIRELO_BUILD_FUZZERS needs clang (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++")
endif()
find_package(yaml-cpp REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(FUZZ_URDFDOM REQUIRED IMPORTED_TARGET urdfdom)

set(UNIRELO_FUZZ_FLAGS -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer -g)
set(EX ${PROJECT_SOURCE_DIR}/examples)

function(unirelo_fuzzer name)
  add_executable(${name} ${name}.cpp ${ARGN})
  target_compile_options(${name} PRIVATE ${UNIRELO_FUZZ_FLAGS})
  target_link_options(${name} PRIVATE ${UNIRELO_FUZZ_FLAGS})
  target_link_libraries(${name} PRIVATE unirelo::unirelo)
  target_compile_features(${name} PRIVATE cxx_std_17)
endfunction()

unirelo_fuzzer(fuzz_checkpoint ${EX}/trainer/src/checkpoint.cpp)
target_include_directories(fuzz_checkpoint PRIVATE ${EX}/trainer/include ${EX}/trainer/src ${EX}/common/include)

unirelo_fuzzer(fuzz_config ${EX}/trainer/src/config.cpp ${EX}/trainer/src/config_registry.cpp
               ${EX}/trainer/src/checkpoint.cpp)
target_include_directories(fuzz_config PRIVATE ${EX}/trainer/include ${EX}/common/include)
target_link_libraries(fuzz_config PRIVATE yaml-cpp)

set(FUZZ_MOTION_SOURCES ${EX}/motion/src/clip.cpp ${EX}/motion/src/reference_set.cpp ${EX}/motion/src/amp_obs.cpp
                        ${EX}/motion/src/kinematics.cpp)
foreach(name fuzz_clip_csv fuzz_manifest)
  unirelo_fuzzer(${name} ${FUZZ_MOTION_SOURCES})
  target_include_directories(${name} PRIVATE ${EX}/motion/include ${EX}/common/include)
  target_link_libraries(${name} PRIVATE PkgConfig::FUZZ_URDFDOM)
endforeach()

unirelo_fuzzer(fuzz_templates ${EX}/sim/src/common.cpp)
target_include_directories(fuzz_templates PRIVATE ${EX}/sim/include ${EX}/common/include)
target_compile_definitions(fuzz_templates PRIVATE G1SIM_MODEL_DIR="${EX}/models/g1" G1SIM_DATA_DIR="${EX}/data/templates")

find_package(nlohmann_json REQUIRED)
unirelo_fuzzer(fuzz_rollout ${EX}/eval/src/rollout.cpp)
target_include_directories(fuzz_rollout PRIVATE ${EX}/eval/include)
target_link_libraries(fuzz_rollout PRIVATE nlohmann_json::nlohmann_json)

unirelo_fuzzer(fuzz_view_target ${EX}/viewer/src/paths.cpp)
target_include_directories(fuzz_view_target PRIVATE ${EX}/viewer/include)
target_link_libraries(fuzz_view_target PRIVATE nlohmann_json::nlohmann_json)
