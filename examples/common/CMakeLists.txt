# The examples' shared lower room: what more than one part needs and no part owns. It links no part.
#   unirelo_g1_common (header-only): facts of the G1 read by motion and sim (the joint-name table),
#                 and the FNV-1a 64 checksum of the files the trainer writes and the evaluator reads.
#   unirelo_onnx: the actor's ONNX file, written by the trainer (`unirelo export`) and read by the
#                 evaluator (`-p policy.onnx`), so the evaluator does not include the trainer.
add_library(unirelo_g1_common INTERFACE)
target_include_directories(unirelo_g1_common INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_features(unirelo_g1_common INTERFACE cxx_std_17)

# ONNX (libonnx-dev: ONNX's protobuf schema and checker), in its own small library so the torch TUs
# never see protobuf's flags. Without ONNX, onnx_export_available() is false and both calls throw.
if("trainer" IN_LIST UNIRELO_EXAMPLE_PARTS OR "eval" IN_LIST UNIRELO_EXAMPLE_PARTS)
  option(UNIRELO_WITH_ONNX "write policy.onnx on export when libonnx-dev is installed" ON)
  if(UNIRELO_WITH_ONNX)
    find_package(Protobuf QUIET)
    find_package(ONNX CONFIG QUIET)
  endif()
  add_library(unirelo_onnx STATIC src/onnx_actor.cpp)
  target_include_directories(unirelo_onnx PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_compile_features(unirelo_onnx PUBLIC cxx_std_17)
  target_link_libraries(unirelo_onnx PRIVATE unirelo_warnings_relaxed)
  set_target_properties(unirelo_onnx PROPERTIES POSITION_INDEPENDENT_CODE ON)
  if(UNIRELO_WITH_ONNX AND TARGET onnx AND Protobuf_FOUND)
    message(STATUS "common: ONNX ${ONNX_VERSION} found: export writes policy.onnx")
    target_link_libraries(unirelo_onnx PRIVATE onnx onnx_proto protobuf::libprotobuf)
    target_compile_definitions(unirelo_onnx PRIVATE UNIRELO_HAS_ONNX=1)
    set(UNIRELO_HAS_ONNX_FORMAT ON PARENT_SCOPE)
  else()
    message(STATUS "common: ONNX not found (libonnx-dev): export writes TorchScript only")
    set(UNIRELO_HAS_ONNX_FORMAT OFF PARENT_SCOPE)
  endif()
endif()
