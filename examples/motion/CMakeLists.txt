# unirelo_motion: G1 kinematics from the URDF (urdfdom), LAFAN1-G1 clip loading, the AMP observation z
# and the reference-window samplers of the three AMP branches; plus the `author_clips` tool that
# writes the shipped default clips in examples/data/motions/. No Bullet, no torch.
find_package(PkgConfig REQUIRED)
pkg_check_modules(URDFDOM REQUIRED IMPORTED_TARGET urdfdom)

set(UNIRELO_G1_URDF ${PROJECT_SOURCE_DIR}/examples/models/g1/g1_29dof.urdf
    CACHE FILEPATH "G1 URDF used by the motion tools and tests")
set(UNIRELO_MOTION_DATA_DIR ${PROJECT_SOURCE_DIR}/examples/data/motions)

add_library(unirelo_motion STATIC
  src/kinematics.cpp
  src/clip.cpp
  src/amp_obs.cpp
  src/reference_set.cpp
  src/clip_check.cpp)
target_include_directories(unirelo_motion PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(unirelo_motion PUBLIC unirelo::unirelo PkgConfig::URDFDOM unirelo_g1_common
                      PRIVATE unirelo_warnings_relaxed)
target_compile_definitions(unirelo_motion PUBLIC
  UNIRELO_G1_URDF_DEFAULT="${UNIRELO_G1_URDF}"
  UNIRELO_MOTION_DATA_DIR_DEFAULT="${UNIRELO_MOTION_DATA_DIR}")
set_target_properties(unirelo_motion PROPERTIES POSITION_INDEPENDENT_CODE ON)

add_executable(author_clips tools/author_clips.cpp)
target_link_libraries(author_clips PRIVATE unirelo_motion unirelo_warnings_relaxed)

if(UNIRELO_BUILD_TESTS)
  find_package(GTest REQUIRED)
  include(GoogleTest)
  file(GLOB UNIRELO_MOTION_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tests/*_test.cpp)
  foreach(src IN LISTS UNIRELO_MOTION_TESTS)
    get_filename_component(name ${src} NAME_WE)
    add_executable(motion_${name} ${src})
    target_link_libraries(motion_${name} PRIVATE unirelo_motion unirelo_warnings_relaxed
                          GTest::gtest GTest::gtest_main)
    gtest_discover_tests(motion_${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "motion"
                         SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]")
  endforeach()
  # The taller-gait variant of the clips (author_clips --walk-height/--stand-height/--walk-bob
  # --stand-clip, docs/motions.md): authored into the build tree, then read back by the clip check
  # (which loads every clip of the manifest, stand.csv included); an out-of-range height is refused.
  set(_tall ${CMAKE_CURRENT_BINARY_DIR}/clips_tall_gait)
  add_test(NAME motion_author_clips_tall_gait
           COMMAND sh -c "$<TARGET_FILE:author_clips> --urdf ${UNIRELO_G1_URDF} --out ${_tall} --walk-height 0.76 --stand-height 0.78 --walk-bob 0.015 --stand-clip && grep -q 'clip stand.csv locomotion' ${_tall}/manifest.txt && $<TARGET_FILE:author_clips> --urdf ${UNIRELO_G1_URDF} --check ${_tall}")
  add_test(NAME motion_author_clips_refuses_a_bad_height
           COMMAND sh -c "$<TARGET_FILE:author_clips> --out ${_tall}_bad --walk-bob 0.2 2>&1 | grep -q 'walk-bob: \"0.2\" is not a height in'")
  set_tests_properties(motion_author_clips_tall_gait motion_author_clips_refuses_a_bad_height PROPERTIES LABELS "motion")
endif()

# `cmake --build B --target motion_clips` rewrites examples/data/motions/ from the current URDF.
add_custom_target(motion_clips
  COMMAND author_clips --urdf ${UNIRELO_G1_URDF} --out ${UNIRELO_MOTION_DATA_DIR}
  DEPENDS author_clips
  COMMENT "Authoring the default reference clips into ${UNIRELO_MOTION_DATA_DIR}"
  VERBATIM)
