cmake_minimum_required(VERSION 3.18)
project(optimaltin_native LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
set(CMAKE_CXX_FLAGS_RELEASE "-O2 -DNDEBUG")

find_package(CGAL REQUIRED)
find_package(Python COMPONENTS Interpreter Development REQUIRED)
find_package(pybind11 CONFIG REQUIRED)

# The core: pure C++ over standard types, linked by the module, the tests and the benchmarks.
file(GLOB CORE_SOURCES CONFIGURE_DEPENDS src/*.cpp)
add_library(optimaltin_core STATIC ${CORE_SOURCES})
target_include_directories(optimaltin_core PUBLIC include)
find_package(Threads REQUIRED)
# GMP and MPFR: exact sums of square roots (radical_sum.cpp).
target_link_libraries(optimaltin_core PUBLIC CGAL::CGAL Threads::Threads gmpxx gmp mpfr)
# No semantic interposition: header predicates inline instead of going through the PLT.
target_compile_options(optimaltin_core PRIVATE -Wall -Wextra -fno-semantic-interposition)

# The Python module: only conversion, validation and GIL handling.
file(GLOB BIND_SOURCES CONFIGURE_DEPENDS python/*.cpp)
pybind11_add_module(_native ${BIND_SOURCES})
target_link_libraries(_native PRIVATE optimaltin_core)

# C++ unit tests (ctest).
enable_testing()
find_package(GTest REQUIRED)  # required: a missing GoogleTest must not skip the C++ tests
file(GLOB TEST_SOURCES CONFIGURE_DEPENDS tests/test_*.cpp)
add_executable(native_tests ${TEST_SOURCES})
target_link_libraries(native_tests PRIVATE optimaltin_core GTest::gtest_main)
include(GoogleTest)
gtest_discover_tests(native_tests)

# Benchmark drivers (not tests): our core and, as the baseline, CGAL's Delaunay_triangulation_2.
file(GLOB BENCH_SOURCES CONFIGURE_DEPENDS bench/*.cpp)
foreach(src ${BENCH_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE optimaltin_core)
endforeach()

# ---------------------------------------------------------------------------------------------
# The GeoPackage bulk writer: a second Python module, optimal_tin.io._gpkg (native/gpkg), the
# only native code that does I/O. Linked with the system SQLite (Debian libsqlite3-dev) so that
# it shares the library with Python's sqlite3 module; the geometry core above stays I/O-free.
find_package(SQLite3 REQUIRED)
pybind11_add_module(_gpkg gpkg/gpkg_bulk.cpp)
target_link_libraries(_gpkg PRIVATE SQLite::SQLite3)
target_compile_options(_gpkg PRIVATE -Wall -Wextra)
