find_package(GTest REQUIRED)
include(GoogleTest)

# One executable per test file: a test file is one concept, and a broken one does not stop
# the others from building.
# Helpers every test may use (scratch folders, image fixtures), compiled once.
add_library(scanvdb_test_support STATIC support/TestSupport.cpp)
target_include_directories(scanvdb_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(scanvdb_test_support PUBLIC scanvdb_analysis GTest::gtest PkgConfig::OIIO)
target_compile_options(scanvdb_test_support PRIVATE ${SCANVDB_WARNINGS} ${SCANVDB_TEST_OPTIONS})

file(GLOB_RECURSE SCANVDB_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*Test.cpp)
foreach(src ${SCANVDB_TEST_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE scanvdb_test_support GTest::gtest_main)
  target_compile_options(${name} PRIVATE ${SCANVDB_WARNINGS} ${SCANVDB_TEST_OPTIONS})
  # A per-test TIMEOUT makes a hang (an endless march) fail instead of blocking CI.
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
endforeach()

# The CLI's option parsers are part of the executable (tools/): their test compiles them in.
target_sources(OptionParsingTest PRIVATE ${PROJECT_SOURCE_DIR}/tools/OptionParsing.cpp)
target_include_directories(OptionParsingTest PRIVATE ${PROJECT_SOURCE_DIR}/tools)
target_link_libraries(OptionParsingTest PRIVATE CLI11::CLI11)

# The SIMD kernels' tests pick each instruction set through Highway's own test hook.
target_link_libraries(SampleRunTest PRIVATE hwy::hwy)
target_link_libraries(LinearSamplerTest PRIVATE hwy::hwy)

# The PNG check inflates the files itself, apart from OpenImageIO and libpng.
target_link_libraries(ImageWriterTest PRIVATE ZLIB::ZLIB)

# The structure stays as docs/BUILDING.md draws it: includes follow the layers, and the
# tree is formatted as .clang-format says.
add_test(NAME structure.layers COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/check_layers.sh)
add_test(NAME structure.format COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/check_format.sh)

# CLI behaviour, end to end through the real executable.
file(GLOB SCANVDB_CLI_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.sh)
foreach(script ${SCANVDB_CLI_TESTS})
  get_filename_component(name ${script} NAME_WE)
  add_test(NAME cli.${name}
           COMMAND bash ${script} $<TARGET_FILE:scanvdb> $<TARGET_FILE:make_samples>)
  set_tests_properties(cli.${name} PROPERTIES TIMEOUT 900)
endforeach()
# What the executable's allocator must do depends on the one it was built with.
set_tests_properties(cli.huge_pages PROPERTIES ENVIRONMENT SCANVDB_ALLOCATOR=${SCANVDB_ALLOCATOR})

# Fuzz inputs under fuzz/ (seeds, and every input that once crashed a reader) replayed through
# the fuzz targets' code without libFuzzer, so that this build and the sanitizer build check
# them on every run (scripts/fuzz.sh fuzzes; docs/FUZZING.md).
file(GLOB SCANVDB_FUZZ_TARGETS CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/fuzz/Fuzz*.cpp)
foreach(src ${SCANVDB_FUZZ_TARGETS})
  get_filename_component(name ${src} NAME_WE)
  add_executable(replay_${name} ${src} ${PROJECT_SOURCE_DIR}/fuzz/ReplayMain.cpp)
  target_link_libraries(replay_${name} PRIVATE scanvdb_lib)
  target_compile_options(replay_${name} PRIVATE ${SCANVDB_WARNINGS} ${SCANVDB_TEST_OPTIONS})
  add_test(NAME fuzz_replay.${name}
           COMMAND replay_${name} ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/${name})
  set_tests_properties(fuzz_replay.${name} PROPERTIES TIMEOUT 300)
endforeach()
