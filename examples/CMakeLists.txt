# The reference stack: minimal example (library only), then the Bullet G1 simulation, the trainer
# and the evaluator, and with the evaluator the browser viewer of its recordings (`unirelo view`).
# Each part has its own CMakeLists.txt.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/minimal/CMakeLists.txt)
  add_subdirectory(minimal)
endif()
# The shared lower room (examples/common) comes first: every part may link it, it links no part.
if(UNIRELO_EXAMPLE_PARTS)
  add_subdirectory(common)
endif()
foreach(sub IN LISTS UNIRELO_EXAMPLE_PARTS)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${sub}/CMakeLists.txt)
    add_subdirectory(${sub})
  endif()
endforeach()
if("eval" IN_LIST UNIRELO_EXAMPLE_PARTS AND NOT "viewer" IN_LIST UNIRELO_EXAMPLE_PARTS AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/viewer/CMakeLists.txt)
  add_subdirectory(viewer)
endif()
