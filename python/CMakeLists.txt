# The Python package: a C++ core (kitchens stepped by action index, a thread-pool vector
# env, exact state snapshots), the pybind11 extension _loadkit over it, and the pure-Python
# layer in loadkit/. The package is assembled in BUILD/python (PYTHONPATH=BUILD/python).
add_library(loadkit_python_core STATIC src/env_core.cc src/vector_env.cc)
target_include_directories(loadkit_python_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(loadkit_python_core PUBLIC loadkit_agent loadkit_kitchen loadkit_nets
                      loadkit_engine loadkit_arena Threads::Threads)

# The core in C++ (both trees, sanitizers included): no heap per step, threads do not
# change bits, snapshots are exact and refuse foreign bytes.
if(LOADKIT_BUILD_TESTS)
  include(GoogleTest)
  add_executable(python_core_tests ${PROJECT_SOURCE_DIR}/tests/python/env_core_test.cc
                 ${PROJECT_SOURCE_DIR}/tests/python/vector_env_test.cc)
  target_link_libraries(python_core_tests PRIVATE loadkit_python_core GTest::gtest
                        GTest::gtest_main)
  gtest_discover_tests(python_core_tests DISCOVERY_TIMEOUT 120
                       WORKING_DIRECTORY ${PROJECT_BINARY_DIR} PROPERTIES LABELS python)
endif()

set(_pkg ${PROJECT_BINARY_DIR}/python/loadkit)
file(GLOB _py_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tests/test_*.py)

if(NOT LOADKIT_PYTHON_MODULE)
  # Visible in ctest's summary as skipped, with the reason in its output.
  if(LOADKIT_BUILD_TESTS)
    add_test(NAME python.skipped
             COMMAND sh -c "echo 'python tests skipped: ${LOADKIT_PYTHON_SKIP}'; exit 77")
    set_tests_properties(python.skipped PROPERTIES SKIP_RETURN_CODE 77 LABELS python)
  endif()
  return()
endif()

pybind11_add_module(_loadkit MODULE NO_EXTRAS src/module.cc src/bind_agent.cc)
target_link_libraries(_loadkit PRIVATE loadkit_python_core)
set_target_properties(_loadkit PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${_pkg})

# The pure-Python files next to the extension, refreshed on every build.
file(GLOB _py_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/loadkit/*.py)
set(_py_outs)
foreach(_src ${_py_srcs})
  get_filename_component(_name ${_src} NAME)
  add_custom_command(OUTPUT ${_pkg}/${_name}
                     COMMAND ${CMAKE_COMMAND} -E copy_if_different ${_src} ${_pkg}/${_name}
                     DEPENDS ${_src} COMMENT "python package: ${_name}")
  list(APPEND _py_outs ${_pkg}/${_name})
endforeach()
add_custom_target(loadkit_python ALL DEPENDS ${_py_outs} _loadkit)

if(LOADKIT_BUILD_TESTS)
  # One ctest case per pytest file; the interpreter is the one CMake found (Debian's).
  set(_env "PYTHONPATH=${PROJECT_BINARY_DIR}/python" "PYTHONDONTWRITEBYTECODE=1"
      "LOADKIT_CLI=${PROJECT_BINARY_DIR}/loadkit")
  foreach(_t ${_py_tests})
    get_filename_component(_name ${_t} NAME_WE)
    string(REGEX REPLACE "^test_" "" _name ${_name})
    add_test(NAME python.${_name}
             COMMAND ${Python3_EXECUTABLE} -m pytest -q -rs -p no:cacheprovider ${_t}
             WORKING_DIRECTORY ${PROJECT_BINARY_DIR})
    set_tests_properties(python.${_name} PROPERTIES ENVIRONMENT "${_env}" LABELS python)
  endforeach()
  # The examples run as the docs show them.
  add_test(NAME python.examples
           COMMAND sh -c "set -e; '${Python3_EXECUTABLE}' '${PROJECT_SOURCE_DIR}/examples/random_agent.py' --steps 300; '${Python3_EXECUTABLE}' '${PROJECT_SOURCE_DIR}/examples/replay_failing_seed.py' --out python_example.trace"
           WORKING_DIRECTORY ${PROJECT_BINARY_DIR})
  # (each script exits non-zero when what it shows does not hold)
  set_tests_properties(python.examples PROPERTIES ENVIRONMENT "${_env}" LABELS python)
endif()
