cmake_minimum_required(VERSION 3.16)
project(unirelo VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "UniReLo: unified humanoid fall recovery to locomotion signals (header-only)")

# Options are ON only when unirelo is the top-level project; as a subproject it adds nothing but
# its target (CLI11's convention).
if(CMAKE_SOURCE_DIR STREQUAL PROJECT_SOURCE_DIR)
  set(UNIRELO_TOP_LEVEL ON)
else()
  set(UNIRELO_TOP_LEVEL OFF)
endif()
option(UNIRELO_BUILD_TESTS "Build unirelo's tests" ${UNIRELO_TOP_LEVEL})
option(UNIRELO_BUILD_EXAMPLES "Build the Bullet G1 simulation, trainer and evaluator" ${UNIRELO_TOP_LEVEL})
option(UNIRELO_BUILD_BENCHMARKS "Build the Google Benchmark suites" ${UNIRELO_TOP_LEVEL})
option(UNIRELO_INSTALL "Generate the install target" ${UNIRELO_TOP_LEVEL})
set(UNIRELO_EXAMPLE_PARTS "motion;sim;trainer;eval" CACHE STRING "Which example parts to configure")
option(UNIRELO_WERROR "Treat warnings in our own code as errors" OFF)
option(UNIRELO_SANITIZE "Build tests with AddressSanitizer + UBSan" OFF)
option(UNIRELO_BUILD_FUZZERS "Build the libFuzzer harnesses of the file loaders (needs clang)" OFF)

include(GNUInstallDirs)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(CGAL REQUIRED)

add_library(unirelo INTERFACE)
add_library(unirelo::unirelo ALIAS unirelo)
target_compile_features(unirelo INTERFACE cxx_std_17)
target_include_directories(unirelo INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(unirelo INTERFACE Eigen3::Eigen CGAL::CGAL)

if(UNIRELO_INSTALL)
  include(CMakePackageConfigHelpers)
  install(TARGETS unirelo EXPORT unireloTargets)
  install(DIRECTORY include/unirelo DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  install(EXPORT unireloTargets NAMESPACE unirelo::
          DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/unirelo)
  configure_package_config_file(cmake/unirelo-config.cmake.in
    ${CMAKE_CURRENT_BINARY_DIR}/unirelo-config.cmake
    INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/unirelo)
  write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/unirelo-config-version.cmake
    COMPATIBILITY SameMajorVersion ARCH_INDEPENDENT)
  install(FILES ${CMAKE_CURRENT_BINARY_DIR}/unirelo-config.cmake
                ${CMAKE_CURRENT_BINARY_DIR}/unirelo-config-version.cmake
          DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/unirelo)
endif()

if(UNIRELO_TOP_LEVEL)
  # Warnings for our own code only: a private, unexported target that our executables link.
  add_library(unirelo_warnings INTERFACE)
  target_compile_options(unirelo_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow
                         -Wnon-virtual-dtor -Wconversion -Wno-sign-conversion
                         $<$<BOOL:${UNIRELO_WERROR}>:-Werror>)
  if(UNIRELO_SANITIZE)
    target_compile_options(unirelo_warnings INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer
                           -fno-sanitize-recover=all)
    target_link_options(unirelo_warnings INTERFACE -fsanitize=address,undefined)
  endif()
  # Relaxed variant for code that includes third-party headers noisy under -Wconversion (torch, Bullet).
  add_library(unirelo_warnings_relaxed INTERFACE)
  target_compile_options(unirelo_warnings_relaxed INTERFACE -Wall -Wextra
                         $<$<BOOL:${UNIRELO_WERROR}>:-Werror>)
  if(UNIRELO_SANITIZE)
    target_compile_options(unirelo_warnings_relaxed INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer
                           -fno-sanitize-recover=all)
    target_link_options(unirelo_warnings_relaxed INTERFACE -fsanitize=address,undefined)
  endif()
endif()

if(UNIRELO_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(UNIRELO_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()
if(UNIRELO_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()
if(UNIRELO_BUILD_FUZZERS)
  add_subdirectory(fuzz)
endif()
