cmake_minimum_required(VERSION 3.25)
project(scanvdb VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(SCANVDB_BUILD_TESTS "Build the GoogleTest suite" ON)
option(SCANVDB_BUILD_BENCH "Build the benchmark program" ON)
option(SCANVDB_BUILD_FUZZERS "Build only the libFuzzer targets (clang; docs/FUZZING.md)" OFF)

# Debian bookworm landmines (see docs/BUILDING.md):
# 1. TBB's config must be found before FindOpenVDB defines its own TBB::tbb.
# 2. FindOpenVDB lives in OpenVDB's cmake folder, not on the default module path.
# 3. OIIO's CMake config names /usr/include/opencv4; its pkg-config file does not.
find_package(TBB CONFIG REQUIRED)
list(APPEND CMAKE_MODULE_PATH /usr/lib/x86_64-linux-gnu/cmake/OpenVDB /usr/lib/cmake/OpenVDB)
find_package(OpenVDB REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(OIIO REQUIRED IMPORTED_TARGET OpenImageIO)
find_package(CLI11 CONFIG REQUIRED)
find_package(nlohmann_json 3 CONFIG REQUIRED)
find_package(Threads REQUIRED)
find_package(ZLIB REQUIRED)

set(SCANVDB_WARNINGS -Wall -Wextra)

configure_file(src/scanvdb/core/Version.h.in
               ${CMAKE_CURRENT_BINARY_DIR}/generated/scanvdb/core/Version.h @ONLY)

if(SCANVDB_BUILD_FUZZERS)
  add_subdirectory(fuzz)
  return()
endif()

file(GLOB_RECURSE SCANVDB_SOURCES CONFIGURE_DEPENDS src/scanvdb/*.cpp)
add_library(scanvdb_lib STATIC ${SCANVDB_SOURCES})
target_include_directories(scanvdb_lib PUBLIC src ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(scanvdb_lib PUBLIC OpenVDB::openvdb TBB::tbb PkgConfig::OIIO
                                         nlohmann_json::nlohmann_json Threads::Threads
                                         Blosc::blosc ZLIB::ZLIB)
target_compile_options(scanvdb_lib PRIVATE ${SCANVDB_WARNINGS})
set_target_properties(scanvdb_lib PROPERTIES OUTPUT_NAME scanvdb)

file(GLOB SCANVDB_TOOL_SOURCES CONFIGURE_DEPENDS tools/*.cpp)
add_executable(scanvdb ${SCANVDB_TOOL_SOURCES})
target_link_libraries(scanvdb PRIVATE scanvdb_lib CLI11::CLI11)
target_compile_options(scanvdb PRIVATE ${SCANVDB_WARNINGS})

add_executable(make_samples samples/make_samples.cpp)
target_link_libraries(make_samples PRIVATE scanvdb_lib CLI11::CLI11)
target_compile_options(make_samples PRIVATE ${SCANVDB_WARNINGS})

if(SCANVDB_BUILD_BENCH)
  file(GLOB SCANVDB_BENCH_SOURCES CONFIGURE_DEPENDS bench/*.cpp)
  if(SCANVDB_BENCH_SOURCES)
    add_executable(scanvdb_bench ${SCANVDB_BENCH_SOURCES})
    target_link_libraries(scanvdb_bench PRIVATE scanvdb_lib CLI11::CLI11)
    target_compile_options(scanvdb_bench PRIVATE ${SCANVDB_WARNINGS})
  endif()
endif()

if(SCANVDB_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
