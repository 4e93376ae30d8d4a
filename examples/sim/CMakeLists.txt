# g1sim: the Unitree G1 29-DoF on Bullet (double-precision build, pkg-config bullet-float64).
find_package(PkgConfig REQUIRED)
pkg_check_modules(G1SIM_BULLET REQUIRED IMPORTED_TARGET bullet-float64)
pkg_check_modules(G1SIM_URDFDOM REQUIRED IMPORTED_TARGET urdfdom)
find_package(TBB REQUIRED)

# Engine-independent task code and the Bullet backend (src/*.cpp); the MuJoCo backend (src/mujoco/)
# is added below when MuJoCo is found.
file(GLOB G1SIM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(g1sim STATIC ${G1SIM_SOURCES})
target_include_directories(g1sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                 PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_compile_features(g1sim PUBLIC cxx_std_17)
# BT_USE_DOUBLE_PRECISION comes with the pkg-config cflags; it must reach every TU that includes Bullet.
target_link_libraries(g1sim PUBLIC unirelo::unirelo
                            PRIVATE PkgConfig::G1SIM_BULLET PkgConfig::G1SIM_URDFDOM TBB::tbb
                                    unirelo_g1_common unirelo_warnings_relaxed)
set(G1SIM_MODEL_DIR ${CMAKE_CURRENT_SOURCE_DIR}/../models/g1)
set(G1SIM_DATA_DIR ${CMAKE_CURRENT_SOURCE_DIR}/../data/templates)
target_compile_definitions(g1sim PRIVATE G1SIM_MODEL_DIR="${G1SIM_MODEL_DIR}"
                                         G1SIM_DATA_DIR="${G1SIM_DATA_DIR}")
# The second physics engine (src/mujoco/, beside the Bullet backend): compiled into g1sim when MuJoCo
# is found, so every client (trainer, evaluator) can pick it with SimConfig::physics.
option(UNIRELO_WITH_MUJOCO "build the MuJoCo physics backend when libmujoco-dev is installed" ON)
# Found by header and library, not by Debian's mujocoConfig.cmake: that file lists an include
# directory of libqhull that the package does not install, which CMake rejects.
if(UNIRELO_WITH_MUJOCO)
  find_path(G1SIM_MUJOCO_INCLUDE mujoco/mujoco.h)
  find_library(G1SIM_MUJOCO_LIBRARY mujoco)
endif()
if(UNIRELO_WITH_MUJOCO AND G1SIM_MUJOCO_INCLUDE AND G1SIM_MUJOCO_LIBRARY)
  message(STATUS "g1sim: MuJoCo found (${G1SIM_MUJOCO_LIBRARY}): physics backend 'mujoco' on")
  file(GLOB G1SIM_MUJOCO_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/mujoco/*.cpp)
  target_sources(g1sim PRIVATE ${G1SIM_MUJOCO_SOURCES})
  target_include_directories(g1sim SYSTEM PRIVATE ${G1SIM_MUJOCO_INCLUDE})
  target_link_libraries(g1sim PRIVATE ${G1SIM_MUJOCO_LIBRARY})
  target_compile_definitions(g1sim PUBLIC G1SIM_HAS_MUJOCO=1)
  set(G1SIM_HAS_MUJOCO ON)
  add_executable(g1_make_mjcf ${CMAKE_CURRENT_SOURCE_DIR}/tools/g1_make_mjcf.cpp)
  target_include_directories(g1_make_mjcf PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
  target_link_libraries(g1_make_mjcf PRIVATE g1sim unirelo_warnings_relaxed)
else()
  message(STATUS "g1sim: MuJoCo not found (libmujoco-dev): physics backend 'mujoco' off")
  set(G1SIM_HAS_MUJOCO OFF)
endif()
set_target_properties(g1sim PROPERTIES POSITION_INDEPENDENT_CODE ON)
add_library(g1sim::g1sim ALIAS g1sim)

# Fallen-pose template generator.
add_executable(g1_make_templates ${CMAKE_CURRENT_SOURCE_DIR}/../tools/g1_make_templates.cpp)
target_link_libraries(g1_make_templates PRIVATE g1sim unirelo_warnings_relaxed)

if(UNIRELO_BUILD_TESTS)
  find_package(GTest REQUIRED)
  file(GLOB G1SIM_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tests/*_test.cpp)
  foreach(src IN LISTS G1SIM_TESTS)
    get_filename_component(name ${src} NAME_WE)
    add_executable(g1sim_${name} ${src})
    target_link_libraries(g1sim_${name} PRIVATE g1sim GTest::gtest_main unirelo_warnings_relaxed)
    # White-box tests may use the library's internal headers (e.g. the contact solver).
    target_include_directories(g1sim_${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
    target_link_libraries(g1sim_${name} PRIVATE PkgConfig::G1SIM_BULLET)
    add_test(NAME g1sim_${name} COMMAND g1sim_${name})
    set_tests_properties(g1sim_${name} PROPERTIES LABELS "sim" TIMEOUT 300)
  endforeach()
  if(G1SIM_HAS_MUJOCO)  # the MJCF writer and Bullet ↔ MuJoCo parity (tests/mujoco)
    file(GLOB G1MJ_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tests/mujoco/*_test.cpp)
    foreach(src IN LISTS G1MJ_TESTS)
      get_filename_component(name ${src} NAME_WE)
      add_executable(g1mj_${name} ${src})
      target_link_libraries(g1mj_${name} PRIVATE g1sim GTest::gtest_main unirelo_warnings_relaxed ${G1SIM_MUJOCO_LIBRARY})
      target_include_directories(g1mj_${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src ${CMAKE_CURRENT_SOURCE_DIR}/tests)
      target_include_directories(g1mj_${name} SYSTEM PRIVATE ${G1SIM_MUJOCO_INCLUDE})
      add_test(NAME g1mj_${name} COMMAND g1mj_${name})
      set_tests_properties(g1mj_${name} PROPERTIES LABELS "sim;mujoco" TIMEOUT 300)
    endforeach()
  endif()
endif()
