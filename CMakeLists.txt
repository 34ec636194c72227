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
list(APPEND CMAKE_MODULE_PATH /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/cmake/OpenVDB
     /usr/lib/cmake/OpenVDB)
find_package(OpenVDB REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(OIIO REQUIRED IMPORTED_TARGET OpenImageIO)
find_package(CLI11 CONFIG REQUIRED)
find_package(nlohmann_json 3 CONFIG REQUIRED)
find_package(Threads REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
find_package(GDCM CONFIG REQUIRED) # un-namespaced targets (gdcmMSFF)
# niftilib's NIFTIConfig.cmake names a library path Debian does not ship: find the parts.
find_path(NIFTI_INCLUDE_DIR nifti2_io.h PATH_SUFFIXES nifti REQUIRED)
find_library(NIFTI2_LIBRARY nifti2 REQUIRED)
find_library(ZNZ_LIBRARY znz REQUIRED)
find_package(ZLIB REQUIRED)
find_package(hwy CONFIG REQUIRED) # Highway: the SIMD kernels, dispatched at run time
# Teem's TeemConfig.cmake gives its target 'teem' the Debian build tree's library path: find the
# library itself (/usr/lib/libteem.so).
find_path(TEEM_INCLUDE_DIR teem/nrrd.h REQUIRED)
find_library(TEEM_LIBRARY teem REQUIRED)

# The instruction set: x86-64-v2 (SSE4.2) where the machine that builds can run it, as
# scripts/setup.sh builds scanvdb on the machine that runs it. Its rounding instruction makes
# every sample's floor() one instruction instead of a branchy sequence (docs/BENCHMARKS.md
# measures the gain); x86-64-v3 (AVX2, FMA) gains nothing more on this code and would round
# differently (fused multiply-adds), so pictures stay the same to the last bit on every CPU.
# Set SCANVDB_ARCH to an empty string for a binary that runs on any x86-64 (docs/BUILDING.md,
# "Instruction set").
if(NOT DEFINED SCANVDB_ARCH)
  set(arch_default "")
  if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64)$")
    include(CheckCXXSourceRuns)
    set(CMAKE_REQUIRED_FLAGS -march=x86-64-v2)
    check_cxx_source_runs(
      "int main() { return __builtin_cpu_supports(\"sse4.2\") && __builtin_cpu_supports(\"popcnt\") ? 0 : 1; }"
      SCANVDB_HOST_RUNS_X86_64_V2)
    unset(CMAKE_REQUIRED_FLAGS)
    if(SCANVDB_HOST_RUNS_X86_64_V2)
      set(arch_default x86-64-v2)
    endif()
  endif()
  set(SCANVDB_ARCH "${arch_default}" CACHE STRING "-march= of every target (empty: the compiler's default)")
endif()
if(SCANVDB_ARCH)
  add_compile_options(-march=${SCANVDB_ARCH})
endif()
message(STATUS "scanvdb instruction set: ${SCANVDB_ARCH}")

set(SCANVDB_WARNINGS -Wall -Wextra)
# Options added after the build type's flags (the last -O wins): SCANVDB_CODE_FLAGS to the code
# that ships (the library, the analysis library, the CLI, make_samples, the bench),
# SCANVDB_TEST_FLAGS to the test code (tests/, the fuzz replays). The tests check the library,
# which keeps the build type's level; test code is mostly OpenVDB templates instantiated for
# code that runs once, and at -O3 half its compile time went to optimising them. The sanitizer
# build (scripts/sanitize.sh) puts UndefinedBehaviorSanitizer in the code flags alone.
# docs/BUILDING.md ("Compile time") has the measurements.
set(SCANVDB_CODE_FLAGS "" CACHE STRING "Extra compile options of the shipped code")
set(SCANVDB_TEST_FLAGS "-O0" CACHE STRING "Extra compile options of the test code")
separate_arguments(SCANVDB_CODE_OPTIONS UNIX_COMMAND "${SCANVDB_CODE_FLAGS}")
separate_arguments(SCANVDB_TEST_OPTIONS UNIX_COMMAND "${SCANVDB_TEST_FLAGS}")

configure_file(src/scanvdb/core/Version.h.in
               ${CMAKE_CURRENT_BINARY_DIR}/generated/scanvdb/core/Version.h @ONLY)

if(SCANVDB_BUILD_FUZZERS)
  add_subdirectory(fuzz)
  return()
endif()

# The library: every area of src/scanvdb but analysis/ (docs/BUILDING.md draws the layers).
# Its headers need OpenVDB and TBB only; OIIO (io/, output/) and cpp-httplib (view/) are
# implementation details.
set(SCANVDB_AREAS core io volume render store output view)
set(SCANVDB_SOURCES)
foreach(area ${SCANVDB_AREAS})
  file(GLOB area_sources CONFIGURE_DEPENDS src/scanvdb/${area}/*.cpp)
  list(APPEND SCANVDB_SOURCES ${area_sources})
endforeach()
# The viewer's page is compiled in from its files (src/scanvdb/view/page/), rebuilt when one
# of them changes.
file(GLOB SCANVDB_PAGE_FILES CONFIGURE_DEPENDS src/scanvdb/view/page/*)
set(SCANVDB_PAGE_SOURCE ${CMAKE_CURRENT_BINARY_DIR}/generated/scanvdb/view/PageAssets.cpp)
add_custom_command(
  OUTPUT ${SCANVDB_PAGE_SOURCE}
  COMMAND ${CMAKE_COMMAND} -DPAGE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/src/scanvdb/view/page
          -DOUTPUT=${SCANVDB_PAGE_SOURCE} -P ${CMAKE_CURRENT_SOURCE_DIR}/src/scanvdb/view/EmbedPage.cmake
  DEPENDS ${SCANVDB_PAGE_FILES} src/scanvdb/view/EmbedPage.cmake
  COMMENT "Embedding the viewer page"
  VERBATIM)
add_library(scanvdb_lib STATIC ${SCANVDB_SOURCES} ${SCANVDB_PAGE_SOURCE})
target_include_directories(scanvdb_lib PUBLIC src ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(scanvdb_lib PUBLIC OpenVDB::openvdb TBB::tbb Threads::Threads
                                  PRIVATE PkgConfig::OIIO PkgConfig::HTTPLIB nlohmann_json::nlohmann_json
                                          gdcmMSFF ${NIFTI2_LIBRARY}
                                          ${ZNZ_LIBRARY} ${TEEM_LIBRARY} Blosc::blosc ZLIB::ZLIB hwy::hwy)
target_include_directories(scanvdb_lib PRIVATE ${NIFTI_INCLUDE_DIR} ${TEEM_INCLUDE_DIR})
target_compile_options(scanvdb_lib PRIVATE ${SCANVDB_WARNINGS} ${SCANVDB_CODE_OPTIONS})
set_target_properties(scanvdb_lib PROPERTIES OUTPUT_NAME scanvdb)
# The SIMD kernels give the scalar code's bits on every instruction set only if no multiply and
# add are fused into one rounding (src/scanvdb/render/SampleRun.h).
set_source_files_properties(src/scanvdb/render/SampleRun.cpp PROPERTIES COMPILE_OPTIONS -ffp-contract=off)

# The analytic truth of the accuracy study and the tests (scenes, floors, error statistics):
# linked by the bench and the tests, never shipped in the library.
file(GLOB SCANVDB_ANALYSIS_SOURCES CONFIGURE_DEPENDS src/scanvdb/analysis/*.cpp)
add_library(scanvdb_analysis STATIC ${SCANVDB_ANALYSIS_SOURCES})
target_link_libraries(scanvdb_analysis PUBLIC scanvdb_lib)
target_compile_options(scanvdb_analysis PRIVATE ${SCANVDB_WARNINGS} ${SCANVDB_CODE_OPTIONS})

file(GLOB SCANVDB_TOOL_SOURCES CONFIGURE_DEPENDS tools/*.cpp)
add_executable(scanvdb ${SCANVDB_TOOL_SOURCES})
target_link_libraries(scanvdb PRIVATE scanvdb_lib CLI11::CLI11 nlohmann_json::nlohmann_json)
target_compile_options(scanvdb PRIVATE ${SCANVDB_WARNINGS} ${SCANVDB_CODE_OPTIONS})
# The executable's allocator (docs/BUILDING.md, "Allocator"): mimalloc, which replaces malloc in
# the whole process and is asked for 2 MiB pages before any library's constructor allocates
# (tools/Allocator.cpp). "system" keeps glibc's malloc: the sanitizer build, whose own allocator
# must see every allocation. The library never chooses an allocator.
set(SCANVDB_ALLOCATOR "mimalloc" CACHE STRING "Allocator of the scanvdb executable: mimalloc or system")
set_property(CACHE SCANVDB_ALLOCATOR PROPERTY STRINGS mimalloc system)
if(SCANVDB_ALLOCATOR STREQUAL "mimalloc")
  find_package(mimalloc CONFIG REQUIRED)
  # A library of the executable itself, its malloc comes before glibc's where every library looks.
  target_link_libraries(scanvdb PRIVATE mimalloc)
  target_compile_definitions(scanvdb PRIVATE SCANVDB_USE_MIMALLOC)
elseif(NOT SCANVDB_ALLOCATOR STREQUAL "system")
  message(FATAL_ERROR "SCANVDB_ALLOCATOR must be mimalloc or system, not '${SCANVDB_ALLOCATOR}'")
endif()

add_executable(make_samples samples/make_samples.cpp)
target_link_libraries(make_samples PRIVATE scanvdb_lib CLI11::CLI11 PkgConfig::OIIO)
target_compile_options(make_samples PRIVATE ${SCANVDB_WARNINGS} ${SCANVDB_CODE_OPTIONS})

if(SCANVDB_BUILD_BENCH)
  file(GLOB SCANVDB_BENCH_SOURCES CONFIGURE_DEPENDS bench/*.cpp)
  if(SCANVDB_BENCH_SOURCES)
    add_executable(scanvdb_bench ${SCANVDB_BENCH_SOURCES})
    target_link_libraries(scanvdb_bench PRIVATE scanvdb_analysis CLI11::CLI11 PkgConfig::OIIO
                                                nlohmann_json::nlohmann_json hwy::hwy)
    target_compile_options(scanvdb_bench PRIVATE ${SCANVDB_WARNINGS} ${SCANVDB_CODE_OPTIONS})
  endif()
endif()

if(SCANVDB_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
