file(GLOB _cli_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_executable(loadkit ${_cli_srcs})
target_link_libraries(loadkit PRIVATE loadkit_agent loadkit_kitchen loadkit_nets loadkit_engine
                      loadkit_arena CLI11::CLI11 PNG::PNG)
# the binary sits at build/loadkit, where the docs say it is
set_target_properties(loadkit PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
