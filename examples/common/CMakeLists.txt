# The examples' shared lower room: what more than one part needs and no part owns. It links no part.
#   unirelo_g1_common (header-only): facts of the G1 read by motion and sim (the joint-name table).
add_library(unirelo_g1_common INTERFACE)
target_include_directories(unirelo_g1_common INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_features(unirelo_g1_common INTERFACE cxx_std_17)

