# The simulation core's unit tests (common, robot, terrain, env): the main build's
# ftquad_tests_core and, for the sanitized projects fuzz/ (ASan + UBSan) and sanitize/
# (TSan), `core_tests` linked with CORE, that project's sanitized build of the core.
function(ftquad_core_test_sources root out)
  set(tests test_config test_robot test_terrain test_env test_failure test_sim_fault)
  list(TRANSFORM tests PREPEND ${root}/tests/)
  list(TRANSFORM tests APPEND .cpp)
  set(${out} ${tests} PARENT_SCOPE)
endfunction()

function(ftquad_add_core_tests root core)
  ftquad_core_test_sources(${root} tests)
  add_executable(core_tests ${tests})
  target_link_libraries(core_tests PRIVATE ${core} GTest::gtest GTest::gtest_main)
  ftquad_test_paths(core_tests ${root})
endfunction()

# What tests/helpers.h needs of a test program built outside the main build: the sources,
# and the main build with its (unsanitized) ftquad for the cases that run the CLI.
function(ftquad_test_paths target root)
  target_compile_definitions(${target} PRIVATE FTQUAD_SOURCE_DIR="${root}" FTQUAD_BUILD_DIR="${root}/build"
                             FTQUAD_BINARY="${root}/build/ftquad")
endfunction()
