find_package(GTest REQUIRED)
include(GoogleTest)

# One executable per public header: tests/<module>_test.cpp (library-only, Eigen + CGAL).
file(GLOB UNIRELO_LIB_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
foreach(src IN LISTS UNIRELO_LIB_TESTS)
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE unirelo::unirelo unirelo_warnings GTest::gtest GTest::gtest_main)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "lib")
endforeach()

# Two translation units that include the umbrella header: catches a missing `inline`.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/link/tu_a.cpp)
  add_executable(two_tu_link_test link/tu_a.cpp link/tu_b.cpp link/main.cpp)
  target_link_libraries(two_tu_link_test PRIVATE unirelo::unirelo unirelo_warnings)
  add_test(NAME two_tu_link_test COMMAND two_tu_link_test)
  set_tests_properties(two_tu_link_test PROPERTIES LABELS "lib")
endif()

# Packaging: install into a temporary prefix and build consumers (find_package and add_subdirectory).
add_test(NAME consumer_packaging COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run.sh)
set_tests_properties(consumer_packaging PROPERTIES LABELS "consumer" TIMEOUT 600)
