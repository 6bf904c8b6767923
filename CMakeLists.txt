# loadkit: one build for the whole engine. Determinism flags live here, once.
cmake_minimum_required(VERSION 3.25)
project(loadkit VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  # Optimized by default: the product is a fast simulator; tests run on the same code.
  set(CMAKE_BUILD_TYPE Release CACHE STRING "" FORCE)
endif()

option(LOADKIT_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(LOADKIT_FUZZ "Build libFuzzer targets (needs clang)" OFF)
option(LOADKIT_BUILD_TESTS "Build the GoogleTest suite" ON)
option(LOADKIT_BUILD_BENCH "Build Google Benchmark targets" ON)
option(LOADKIT_PYTHON "Build the Python package (python/) when pybind11 and Python 3 are found" ON)

# ---- determinism flags (applied to every project target through loadkit_flags) ----
add_library(loadkit_flags INTERFACE)
target_compile_options(loadkit_flags INTERFACE
  # a*b+c must round twice on every machine; fused multiply-add would change bits.
  -ffp-contract=off
  # never fast-math: it licenses reassociation, i.e. different sums per build.
  -fno-fast-math
  # one fixed ISA level, never the build host's own: same instructions on every x86-64-v3 host.
  -march=x86-64-v3
  # errno from sqrt etc. is not state we want; it also blocks inlining sqrt.
  -fno-math-errno
  # project code is warning-clean.
  -Wall -Wextra -Werror
  # ...except GCC 12's -Wmaybe-uninitialized, which fires inside Eigen/FCL templates
  # (reported at our inlining sites, so SYSTEM includes do not silence it).
  $<$<CXX_COMPILER_ID:GNU>:-Wno-maybe-uninitialized>)
target_compile_definitions(loadkit_flags INTERFACE
  # Eigen's fast paths (e.g. vectorized sin/cos) change bits; keep exact ones.
  EIGEN_FAST_MATH=0
  # one thread per learner: no OpenMP-split reductions inside Eigen.
  EIGEN_DONT_PARALLELIZE
  # lets the allocation guard forbid Eigen heap use in hot paths.
  EIGEN_RUNTIME_NO_MALLOC
  # Eigen's GEMM packs operand panels on the stack up to this many bytes, on the heap past
  # it; nets/layers.cc keeps every panel under it (docs/nets.md). Set here, for every file:
  # the GEMM templates are instantiated in several files and the linker keeps one copy, so
  # a value set in one file only is an ODR violation (clang's build kept the 128 KB default
  # copy from nets/benchmark.cc and the learner's products allocated).
  EIGEN_STACK_ALLOCATION_LIMIT=2097152)

# Sanitizer trees. LOADKIT_SANITIZE: ASan+UBSan on everything, UBSan fatal (no recovery).
# LOADKIT_FUZZ (clang only): the same sanitizers plus libFuzzer coverage on every project
# object; fuzz targets add -fsanitize=fuzzer (fuzz/CMakeLists.txt). Both together are the
# one clang tree of scripts/test.sh (build-san): unit tests and fuzz targets from the same
# objects. LOADKIT_FUZZ alone keeps the flags of the manual fuzz tree (build-fuzz), whose
# UBSan reports are made fatal at run time by scripts/fuzz.sh (UBSAN_OPTIONS=halt_on_error=1).
if(LOADKIT_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "LOADKIT_FUZZ needs clang (CC=clang-14 CXX=clang++-14)")
  endif()
  # Every project object is coverage-instrumented; fuzz targets add -fsanitize=fuzzer.
  target_compile_options(loadkit_flags INTERFACE -fsanitize=fuzzer-no-link,address,undefined
                         -fno-omit-frame-pointer)
  target_link_options(loadkit_flags INTERFACE -fsanitize=address,undefined)
  target_compile_definitions(loadkit_flags INTERFACE LOADKIT_SANITIZE=1 LOADKIT_FUZZ=1)
  if(LOADKIT_SANITIZE)
    target_compile_options(loadkit_flags INTERFACE -fno-sanitize-recover=all)
  endif()
elseif(LOADKIT_SANITIZE)
  target_compile_options(loadkit_flags INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer
                         -fno-sanitize-recover=all)
  target_link_options(loadkit_flags INTERFACE -fsanitize=address,undefined)
  target_compile_definitions(loadkit_flags INTERFACE LOADKIT_SANITIZE=1)
endif()

# ---- dependencies: Debian packages only (scripts/setup.sh installs them) ----
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(fcl REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(CCD REQUIRED IMPORTED_TARGET ccd)
find_package(PNG REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)  # JSON written or read by the product
find_package(Threads REQUIRED)
find_package(nlohmann_json 3 REQUIRED)  # JSON output and input (sweep status --json)
if(LOADKIT_BUILD_TESTS)
  find_package(GTest REQUIRED)
endif()
if(LOADKIT_BUILD_BENCH)
  find_package(benchmark REQUIRED)
endif()

# Dependency headers are SYSTEM so -Werror applies to our code only.
get_target_property(_eigen_inc Eigen3::Eigen INTERFACE_INCLUDE_DIRECTORIES)
set_target_properties(Eigen3::Eigen PROPERTIES INTERFACE_SYSTEM_INCLUDE_DIRECTORIES "${_eigen_inc}")
get_target_property(_fcl_inc fcl INTERFACE_INCLUDE_DIRECTORIES)
if(_fcl_inc)
  set_target_properties(fcl PROPERTIES INTERFACE_SYSTEM_INCLUDE_DIRECTORIES "${_fcl_inc}")
endif()

# The Python extension (python/CMakeLists.txt) links the module libraries into a shared
# object, so they are compiled position-independent when it is built. Sanitizer trees skip
# it: an ASan-instrumented extension cannot be loaded into the uninstrumented interpreter.
include(python/find_python.cmake)
if(LOADKIT_PYTHON_MODULE)
  set(CMAKE_POSITION_INDEPENDENT_CODE ON)
endif()

# Helper: one static library per module from the sources in its folder.
# Sources are globbed so that modules grow without editing a shared list.
function(loadkit_module name dir)
  file(GLOB _srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
  if(NOT _srcs)  # a module that has only headers so far
    set(_srcs ${PROJECT_BINARY_DIR}/generated/empty_${name}.cc)
    file(WRITE ${_srcs} "// no sources yet\n")
  endif()
  add_library(${name} STATIC ${_srcs})
  target_include_directories(${name} PUBLIC ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}/generated)
  target_link_libraries(${name} PUBLIC loadkit_flags)
endfunction()

add_subdirectory(arena)
add_subdirectory(engine)
add_subdirectory(kitchen)
add_subdirectory(nets)
add_subdirectory(agent)
add_subdirectory(cli)
if(LOADKIT_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(LOADKIT_BUILD_BENCH)
  add_subdirectory(bench)
endif()
add_subdirectory(python)
# Always: libFuzzer binaries with LOADKIT_FUZZ, regression replays in ctest otherwise.
add_subdirectory(fuzz)
