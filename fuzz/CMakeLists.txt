# libFuzzer targets: fuzz/<name>_fuzz.cc, each defining LLVMFuzzerTestOneInput.
# - With LOADKIT_FUZZ=ON (clang): <name>_fuzz binaries linked with -fsanitize=fuzzer,
#   run by scripts/fuzz.sh. With LOADKIT_BUILD_TESTS=ON as well (the sanitizer tree of
#   scripts/test.sh), ctest's fuzz.<name>.replay runs that binary once over
#   fuzz/regressions/<name>/ and fuzz/corpus/<name>/ (libFuzzer -runs=0: every input
#   once, no mutation, nothing written).
# - Otherwise: <name>_replay binaries with a plain main() that feeds every file of
#   fuzz/regressions/<name>/ and fuzz/corpus/<name>/ to the target; ctest runs them, so
#   every input that ever failed stays fixed.
# FuzzedDataProvider.h is header-only and ships with clang; GCC replay builds use it too,
# through a link in a directory of its own (clang's whole include dir would shadow GCC's).
file(GLOB _fdp_files /usr/lib/llvm-*/lib/clang/*/include/fuzzer/FuzzedDataProvider.h)
if(NOT _fdp_files)
  message(FATAL_ERROR "FuzzedDataProvider.h not found: install clang-14 (scripts/setup.sh)")
endif()
list(GET _fdp_files 0 _fdp)
set(LOADKIT_FDP_INCLUDE ${PROJECT_BINARY_DIR}/generated/fdp)
file(MAKE_DIRECTORY ${LOADKIT_FDP_INCLUDE}/fuzzer)
file(CREATE_LINK ${_fdp} ${LOADKIT_FDP_INCLUDE}/fuzzer/FuzzedDataProvider.h SYMBOLIC)
file(GLOB _fuzz_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_fuzz.cc)
foreach(src ${_fuzz_srcs})
  get_filename_component(_name ${src} NAME_WE)
  string(REGEX REPLACE "_fuzz$" "" target ${_name})
  # A target names the modules it needs in a first-line comment: `// fuzz-libs: a b c`
  # (default: all), so a fuzz build compiles only what the target uses.
  file(STRINGS ${src} _libline LIMIT_COUNT 1 REGEX "^// fuzz-libs:")
  if(_libline)
    string(REGEX REPLACE "^// fuzz-libs: *" "" _libline "${_libline}")
    separate_arguments(_libs UNIX_COMMAND "${_libline}")
  else()
    set(_libs loadkit_agent loadkit_kitchen loadkit_nets loadkit_engine loadkit_arena)
  endif()
  if(LOADKIT_FUZZ)
    add_executable(${target}_fuzz ${src})
    target_link_libraries(${target}_fuzz PRIVATE ${_libs})
    target_link_options(${target}_fuzz PRIVATE -fsanitize=fuzzer)
    if(LOADKIT_BUILD_TESTS)
      add_test(NAME fuzz.${target}.replay
               COMMAND ${target}_fuzz -runs=0 ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${target}
                       ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${target})
      set_tests_properties(fuzz.${target}.replay PROPERTIES LABELS fuzz)
    endif()
  else()
    add_executable(${target}_replay ${src} ${CMAKE_CURRENT_SOURCE_DIR}/replay_main.cc)
    target_link_libraries(${target}_replay PRIVATE ${_libs})
    target_include_directories(${target}_replay SYSTEM PRIVATE ${LOADKIT_FDP_INCLUDE})
    if(LOADKIT_BUILD_TESTS)
      add_test(NAME fuzz.${target}.replay
               COMMAND ${target}_replay ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${target}
                       ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${target})
      set_tests_properties(fuzz.${target}.replay PROPERTIES LABELS fuzz)
    endif()
  endif()
endforeach()
