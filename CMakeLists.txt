cmake_minimum_required(VERSION 3.25)
project(autowpt VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(AUTOWPT_SANITIZE "Build with AddressSanitizer and UBSan" OFF)
option(AUTOWPT_WITH_TORCH "Build the LibTorch part (neural planners)" ON)
option(AUTOWPT_BUILD_TESTS "Build the test suite" ON)
option(AUTOWPT_BUILD_BENCH "Build the benchmarks" ON)
option(AUTOWPT_FUZZ "Build the libFuzzer harnesses (clang; scripts/fuzz.sh)" OFF)
option(AUTOWPT_WITH_PYTHON "Build the Python package (needs python3-dev and pybind11-dev)" ON)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

# Warnings are errors for our own code (our style: warnings as errors).
add_library(autowpt_warnings INTERFACE)
# -Wno-restrict: GCC 12 false positive on std::string concatenation (GCC PR 105651).
target_compile_options(autowpt_warnings INTERFACE -Wall -Wextra -Wpedantic -Werror
  $<$<CXX_COMPILER_ID:GNU>:-Wno-restrict>)

if(AUTOWPT_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined -O1)
  add_link_options(-fsanitize=address,undefined)
endif()
if(AUTOWPT_FUZZ)
  # Coverage for libFuzzer everywhere; the harnesses add libFuzzer's main (fuzz/).
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined -O1 -g)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(fmt REQUIRED)
find_package(Boost 1.74 REQUIRED)
find_package(PkgConfig)
if(PKG_CONFIG_FOUND)
  pkg_check_modules(CAIRO IMPORTED_TARGET cairo)
endif()
if(NOT TARGET PkgConfig::CAIRO)
  # Without pkg-config's files (the unpacked prefix of scripts/cuda-prefix.sh): the header and
  # the library alone, which is all autowpt uses of Cairo.
  find_path(AUTOWPT_CAIRO_INCLUDE cairo.h PATH_SUFFIXES cairo REQUIRED)
  find_library(AUTOWPT_CAIRO_LIBRARY NAMES cairo REQUIRED)
  add_library(PkgConfig::CAIRO INTERFACE IMPORTED)
  set_target_properties(PkgConfig::CAIRO PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${AUTOWPT_CAIRO_INCLUDE}"
                                                    INTERFACE_LINK_LIBRARIES "${AUTOWPT_CAIRO_LIBRARY}")
endif()

add_subdirectory(src/core)
if(AUTOWPT_WITH_TORCH)
  find_package(Torch REQUIRED)
  add_subdirectory(src/neural)
endif()
add_subdirectory(src/cli)
if(AUTOWPT_WITH_PYTHON AND NOT AUTOWPT_SANITIZE AND NOT AUTOWPT_FUZZ)
  # Debian's python3, where python3-numpy and python3-torch are (not a pyenv or venv on PATH).
  if(NOT Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python3_EXECUTABLE /usr/bin/python3)
  endif()
  find_package(Python3 COMPONENTS Interpreter Development.Module)
  set(PYBIND11_FINDPYTHON ON)
  find_package(pybind11 CONFIG QUIET)
  if(Python3_FOUND AND pybind11_FOUND)
    add_subdirectory(python/native ${CMAKE_BINARY_DIR}/python-native)  # its build files outside build/python, the package
  else()
    message(STATUS "autowpt: no Python package (install python3-dev and pybind11-dev: scripts/install-deps.sh)")
  endif()
endif()

if(AUTOWPT_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(AUTOWPT_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(AUTOWPT_FUZZ)
  add_subdirectory(fuzz)
endif()
