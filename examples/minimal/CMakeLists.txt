add_executable(unirelo_minimal minimal.cpp)
target_link_libraries(unirelo_minimal PRIVATE unirelo::unirelo unirelo_warnings)
add_test(NAME minimal_example COMMAND unirelo_minimal)
set_tests_properties(minimal_example PROPERTIES LABELS "lib")
