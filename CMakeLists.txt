cmake_minimum_required(VERSION 3.22)
project(pararom VERSION 0.1.0 DESCRIPTION "Reduced-order aerodynamic models of parachute-payload systems"
        LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(PARAROM_SANITIZE "Build with address and undefined-behaviour sanitizers" OFF)
option(PARAROM_WERROR "Treat warnings in project code as errors" ON)
option(PARAROM_BUILD_TESTS "Build the Catch2 test suite" ON)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER "${CCACHE_PROGRAM}")
endif()

include(cmake/project_warnings.cmake)

# Third-party libraries: Debian 12 packages only (see scripts/setup.sh).
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(SUNDIALS 6 REQUIRED)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(tomlplusplus REQUIRED)
find_package(CLI11 REQUIRED)
find_package(fmt REQUIRED)
find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(MPI REQUIRED COMPONENTS C)
find_library(GMSH_LIBRARY gmsh REQUIRED)
find_path(GMSH_INCLUDE_DIR gmsh.h REQUIRED)

# One folder = one library. Dependencies point one way (DESIGN.md):
#   datasets, dynamics, rans <- coupling <- app;  datasets, dynamics <- rom <- app
add_subdirectory(datasets)
add_subdirectory(dynamics)
add_subdirectory(rans)
add_subdirectory(coupling)
add_subdirectory(rom)
add_subdirectory(app)

if(PARAROM_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
