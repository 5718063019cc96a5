find_package(GTest REQUIRED)
include(GoogleTest)

# Components for tests only, kept out of the normal search path.
set(HUBOT_TEST_COMPONENT_DIR ${CMAKE_CURRENT_BINARY_DIR}/test_components)
set(HUBOT_BROKEN_COMPONENT_DIR ${CMAKE_CURRENT_BINARY_DIR}/broken_components)
set(test_components 1:test_talker 2:test_listener 3:test_commander 4:test_faulty)
foreach(entry ${test_components})
  string(REPLACE ":" ";" parts ${entry})
  list(GET parts 0 n)
  list(GET parts 1 name)
  add_library(hubot_component_${name} MODULE components/test_components.cpp)
  target_compile_definitions(hubot_component_${name} PRIVATE HUBOT_TEST_COMPONENT=${n})
  target_link_libraries(hubot_component_${name} PRIVATE hubot::runtime hubot_warnings)
  set_target_properties(hubot_component_${name} PROPERTIES
    LIBRARY_OUTPUT_DIRECTORY ${HUBOT_TEST_COMPONENT_DIR} CXX_VISIBILITY_PRESET hidden)
  list(APPEND test_component_targets hubot_component_${name})
endforeach()
set(broken 1:broken_nosymbol 2:broken_misnamed 3:broken_abi 4:broken_undefined)
foreach(entry ${broken})
  string(REPLACE ":" ";" parts ${entry})
  list(GET parts 0 n)
  list(GET parts 1 name)
  add_library(hubot_component_${name} MODULE broken/broken_plugins.cpp)
  target_compile_definitions(hubot_component_${name} PRIVATE BROKEN_KIND=${n})
  target_link_libraries(hubot_component_${name} PRIVATE hubot::runtime)
  set_target_properties(hubot_component_${name} PROPERTIES
    LIBRARY_OUTPUT_DIRECTORY ${HUBOT_BROKEN_COMPONENT_DIR})
  list(APPEND test_component_targets hubot_component_${name})
endforeach()

add_library(hubot_test_main STATIC test_main.cpp)
target_link_libraries(hubot_test_main PUBLIC GTest::gtest GTest::gmock hubot::testing)
target_compile_definitions(hubot_test_main PUBLIC
  HUBOT_TEST_COMPONENT_DIR="${HUBOT_TEST_COMPONENT_DIR}"
  HUBOT_BROKEN_COMPONENT_DIR="${HUBOT_BROKEN_COMPONENT_DIR}"
  HUBOT_TEST_GRAPHS="${CMAKE_CURRENT_SOURCE_DIR}/graphs"
  HUBOT_LAUNCH_CONFIGS="${PROJECT_SOURCE_DIR}/launch_configs"
  HUBOT_BIN="$<TARGET_FILE:hubot>")

# hubot_test(NAME): tests/NAME_test.cpp, discovered by CTest one test case at a time.
function(hubot_test name)
  add_executable(${name}_test ${name}_test.cpp)
  target_link_libraries(${name}_test PRIVATE hubot_test_main hubot_warnings ${ARGN})
  add_dependencies(${name}_test hubot ${test_component_targets} hubot_component_motion_generator
                   hubot_component_motion_monitor)
  gtest_discover_tests(${name}_test DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
endfunction()

hubot_test(idl fastrtps)
hubot_test(cdr fastrtps)
hubot_test(graph)
hubot_test(plugin)
hubot_test(runtime)
hubot_test(harness)
hubot_test(cli)
