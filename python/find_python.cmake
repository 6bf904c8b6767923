# Decides whether the Python extension is built (included from the top CMakeLists.txt before
# the module libraries, which must then be position-independent). Sets:
#   LOADKIT_PYTHON_MODULE  ON when python/ builds the _loadkit extension
#   LOADKIT_PYTHON_SKIP    why not (shown by the python.* ctest cases that are skipped)
#   Python3_EXECUTABLE     the interpreter the tests run
# The interpreter is Debian's /usr/bin/python3 when it exists (numpy and pytest come from
# Debian packages; a python earlier on PATH, e.g. a pyenv shim, has neither); another one
# can be given with -DPython3_EXECUTABLE=...
set(LOADKIT_PYTHON_MODULE OFF)
set(LOADKIT_PYTHON_SKIP "")
if(NOT LOADKIT_PYTHON)
  set(LOADKIT_PYTHON_SKIP "LOADKIT_PYTHON is OFF")
elseif(LOADKIT_SANITIZE OR LOADKIT_FUZZ)
  # An ASan runtime must be the first library of the process: an instrumented extension in
  # an uninstrumented interpreter needs LD_PRELOAD of libasan, and then reports the
  # interpreter's own leaks. The Release tree tests the package; the sanitizers test the
  # same C++ core through python_core_tests.
  set(LOADKIT_PYTHON_SKIP "the Python package is not built in a sanitizer tree")
else()
  if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python interpreter of the package tests")
  endif()
  find_package(Python3 COMPONENTS Interpreter Development.Module)
  if(NOT Python3_Interpreter_FOUND)
    set(LOADKIT_PYTHON_SKIP "no Python 3 interpreter found")
  elseif(NOT Python3_Development.Module_FOUND)
    set(LOADKIT_PYTHON_SKIP "Python 3 headers not found (Debian: python3-dev; scripts/setup.sh)")
  else()
    find_package(pybind11 CONFIG QUIET)
    if(NOT pybind11_FOUND)
      set(LOADKIT_PYTHON_SKIP "pybind11 not found (Debian: pybind11-dev; scripts/setup.sh)")
    else()
      set(LOADKIT_PYTHON_MODULE ON)
    endif()
  endif()
endif()
if(LOADKIT_PYTHON_MODULE)
  message(STATUS "loadkit: Python package with ${Python3_EXECUTABLE} (pybind11 ${pybind11_VERSION})")
else()
  message(STATUS "loadkit: Python package not built: ${LOADKIT_PYTHON_SKIP}")
endif()
