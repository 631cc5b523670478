# The simulation core's unit tests (common, robot, terrain, env; cmake/sources.cmake's
# FTQUAD_CORE_TESTS, which the main build's ftquad_tests_core runs too) as `core_tests` for
# the sanitized projects fuzz/ (ASan + UBSan) and sanitize/ (TSan), linked with CORE: that
# project's sanitized build of the core.
function(ftquad_add_core_tests root core)
  add_executable(core_tests ${FTQUAD_CORE_TESTS})
  target_include_directories(core_tests PRIVATE ${root}/tests)
  target_link_libraries(core_tests PRIVATE ${core} GTest::gtest GTest::gtest_main)
  ftquad_test_paths(core_tests ${root})
endfunction()

# What tests/helpers.h needs of a test program built outside the main build: the sources,
# and the main build with its (unsanitized) ftquad for the cases that run the CLI.
function(ftquad_test_paths target root)
  target_compile_definitions(${target} PRIVATE FTQUAD_SOURCE_DIR="${root}" FTQUAD_BUILD_DIR="${root}/build"
                             FTQUAD_BINARY="${root}/build/ftquad")
endfunction()
