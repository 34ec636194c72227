# libFuzzer targets for every reader (docs/FUZZING.md). Configured on its own, with clang:
#   cmake -S . -B build-fuzz -DSCANVDB_BUILD_FUZZERS=ON -DCMAKE_CXX_COMPILER=clang++
# The readers (core, io, the .vdb file and its checks) are built again with the fuzzer's
# coverage instrumentation and AddressSanitizer + UndefinedBehaviorSanitizer; nothing else of
# scanvdb is built in that tree.

if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "SCANVDB_BUILD_FUZZERS needs clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++")
endif()

# Alignment reports stay recoverable so that scripts/sanitizers/ubsan.supp can silence the one in TBB's
# concurrent_hash_map (a flag stored in a node pointer); every other report is fatal.
set(SCANVDB_FUZZ_SANITIZERS -fsanitize=address,undefined -fno-sanitize-recover=all
                            -fsanitize-recover=alignment
                            -fno-omit-frame-pointer -g1 -O1)
# The .vdb file code is every store/Vdb*.cpp (the NanoVDB writer is not a reader).
file(GLOB SCANVDB_FUZZ_LIB_SOURCES CONFIGURE_DEPENDS
     ${PROJECT_SOURCE_DIR}/src/scanvdb/core/*.cpp ${PROJECT_SOURCE_DIR}/src/scanvdb/io/*.cpp
     ${PROJECT_SOURCE_DIR}/src/scanvdb/store/Vdb*.cpp)
list(APPEND SCANVDB_FUZZ_LIB_SOURCES ${PROJECT_SOURCE_DIR}/src/scanvdb/volume/NonFinite.cpp
                                     ${PROJECT_SOURCE_DIR}/src/scanvdb/volume/ValueRange.cpp)
add_library(scanvdb_fuzz_lib STATIC ${SCANVDB_FUZZ_LIB_SOURCES})
target_include_directories(scanvdb_fuzz_lib PUBLIC ${PROJECT_SOURCE_DIR}/src
                                                   ${PROJECT_BINARY_DIR}/generated)
target_link_libraries(scanvdb_fuzz_lib PUBLIC OpenVDB::openvdb TBB::tbb PkgConfig::OIIO
                                              Threads::Threads Blosc::blosc ZLIB::ZLIB gdcmMSFF
                                              ${NIFTI2_LIBRARY} ${ZNZ_LIBRARY} ${TEEM_LIBRARY})
target_include_directories(scanvdb_fuzz_lib PRIVATE ${NIFTI_INCLUDE_DIR} ${TEEM_INCLUDE_DIR})
target_compile_options(scanvdb_fuzz_lib PRIVATE ${SCANVDB_WARNINGS} ${SCANVDB_FUZZ_SANITIZERS}
                                                -fsanitize=fuzzer-no-link)

file(GLOB SCANVDB_FUZZ_TARGETS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/Fuzz*.cpp)
foreach(src ${SCANVDB_FUZZ_TARGETS})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE scanvdb_fuzz_lib)
  target_compile_options(${name} PRIVATE ${SCANVDB_WARNINGS} ${SCANVDB_FUZZ_SANITIZERS}
                                         -fsanitize=fuzzer)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
endforeach()

# Writes the seed corpora from the samples (fuzz/MakeSeeds.cpp).
add_executable(fuzz_make_seeds MakeSeeds.cpp ScanSeeds.cpp)
target_link_libraries(fuzz_make_seeds PRIVATE scanvdb_fuzz_lib)
target_include_directories(fuzz_make_seeds PRIVATE ${NIFTI_INCLUDE_DIR})
target_compile_options(fuzz_make_seeds PRIVATE ${SCANVDB_WARNINGS} ${SCANVDB_FUZZ_SANITIZERS})
target_link_options(fuzz_make_seeds PRIVATE -fsanitize=address,undefined)
