loadkit_module(loadkit_engine engine)
target_link_libraries(loadkit_engine PUBLIC loadkit_arena Eigen3::Eigen fcl PkgConfig::CCD)
# Build facts compiled into the binary (the fingerprint stored in traces and checkpoints).
# The compile options may hold generator expressions ($<$<CXX_COMPILER_ID:GNU>:...>): they
# are evaluated for this build by file(GENERATE), and options that evaluate to nothing are
# dropped, so the flags line names what the compiler was given.
set(_flags "$<JOIN:$<FILTER:$<TARGET_PROPERTY:loadkit_flags,INTERFACE_COMPILE_OPTIONS>,EXCLUDE,^$>, >")
get_target_property(_defs loadkit_flags INTERFACE_COMPILE_DEFINITIONS)
string(REPLACE ";" " " _defs "${_defs}")
set(LOADKIT_FLAGS_STRING "${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_${CMAKE_BUILD_TYPE}} ${_flags} ${_defs}")
string(STRIP "${LOADKIT_FLAGS_STRING}" LOADKIT_FLAGS_STRING)
set(LOADKIT_COMPILER_STRING "${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER_VERSION}")
configure_file(${CMAKE_CURRENT_SOURCE_DIR}/build_info.h.in
               ${CMAKE_CURRENT_BINARY_DIR}/build_info.h.genex @ONLY)
file(GENERATE OUTPUT ${PROJECT_BINARY_DIR}/generated/engine/build_info.h
     INPUT ${CMAKE_CURRENT_BINARY_DIR}/build_info.h.genex TARGET loadkit_engine)
# engine/json.h: the product's JSON output (header-only, Debian nlohmann-json3-dev)
target_link_libraries(loadkit_engine PUBLIC nlohmann_json::nlohmann_json)
