# Components for tests only, kept out of the normal search path.
set(HUBOT_TEST_COMPONENT_DIR ${CMAKE_CURRENT_BINARY_DIR}/test_components)
set(HUBOT_BROKEN_COMPONENT_DIR ${CMAKE_CURRENT_BINARY_DIR}/broken_components)
hubot_add_component_variants(SOURCE components/test_components.cpp DEFINE HUBOT_TEST_COMPONENT
  DIR ${HUBOT_TEST_COMPONENT_DIR} OUT good_targets
  VARIANTS 1:test_talker 2:test_listener 3:test_commander 4:test_faulty)
hubot_add_component_variants(SOURCE broken/broken_plugins.cpp DEFINE BROKEN_KIND
  DIR ${HUBOT_BROKEN_COMPONENT_DIR} OUT broken_targets
  VARIANTS 1:broken_nosymbol 2:broken_misnamed 3:broken_abi 4:broken_undefined)
set(test_component_targets ${good_targets} ${broken_targets})

add_library(hubot_test_main STATIC test_main.cpp)
target_link_libraries(hubot_test_main PUBLIC GTest::gtest GTest::gmock hubot::testing)
target_compile_definitions(hubot_test_main PUBLIC
  HUBOT_TEST_COMPONENT_DIR="${HUBOT_TEST_COMPONENT_DIR}"
  HUBOT_BROKEN_COMPONENT_DIR="${HUBOT_BROKEN_COMPONENT_DIR}"
  HUBOT_TEST_GRAPHS="${CMAKE_CURRENT_SOURCE_DIR}/graphs"
  HUBOT_LAUNCH_CONFIGS="${PROJECT_SOURCE_DIR}/launch_configs"
  HUBOT_BIN="$<TARGET_FILE:hubot>")

# hubot_test(NAME [LIBS...] [FIXTURES fixture...]): tests/NAME_test.cpp, discovered by CTest
# one test case at a time; FIXTURES are the CTest fixtures its cases need (installed packages).
function(hubot_test name)
  cmake_parse_arguments(ARG "" "" "FIXTURES" ${ARGN})
  add_executable(${name}_test ${name}_test.cpp)
  target_link_libraries(${name}_test PRIVATE hubot_test_main hubot_warnings ${ARG_UNPARSED_ARGUMENTS})
  add_dependencies(${name}_test hubot ${test_component_targets} hubot_component_motion_generator
                   hubot_component_motion_monitor hubot_component_recorder hubot_component_player)
  if(ARG_FIXTURES)
    gtest_discover_tests(${name}_test DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300 FIXTURES_REQUIRED "${ARG_FIXTURES}")
  else()
    gtest_discover_tests(${name}_test DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
  endif()
endfunction()

hubot_test(idl fastrtps)
hubot_test(cdr fastrtps)
hubot_test(graph)
hubot_test(plugin)
hubot_test(runtime)
hubot_test(harness)
hubot_test(cli hubot_bag hubot_learning)
hubot_test(recorder hubot_bag FIXTURES mcap_reader)
target_compile_definitions(recorder_test PRIVATE HUBOT_MCAP_READER_SCRIPT="${CMAKE_BINARY_DIR}/npm/mcap_reader/read_mcap.mjs")
hubot_test(player hubot_bag)
