loadkit_module(loadkit_engine engine)
target_link_libraries(loadkit_engine PUBLIC loadkit_arena Eigen3::Eigen fcl PkgConfig::CCD)
# Build facts compiled into the binary (the fingerprint stored in traces and checkpoints).
get_target_property(_flags loadkit_flags INTERFACE_COMPILE_OPTIONS)
get_target_property(_defs loadkit_flags INTERFACE_COMPILE_DEFINITIONS)
string(REPLACE ";" " " LOADKIT_FLAGS_STRING "${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_${CMAKE_BUILD_TYPE}} ${_flags} ${_defs}")
string(STRIP "${LOADKIT_FLAGS_STRING}" LOADKIT_FLAGS_STRING)
set(LOADKIT_COMPILER_STRING "${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER_VERSION}")
configure_file(${CMAKE_CURRENT_SOURCE_DIR}/build_info.h.in ${PROJECT_BINARY_DIR}/generated/engine/build_info.h @ONLY)
