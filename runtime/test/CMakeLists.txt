# The runtime's tests and the fixtures every component-hosting test shares: test components,
# broken plugins, test graphs and the entry point that puts the test components on the path.
set(HUBOT_TEST_COMPONENT_DIR ${CMAKE_CURRENT_BINARY_DIR}/test_components)
set(HUBOT_BROKEN_COMPONENT_DIR ${CMAKE_CURRENT_BINARY_DIR}/broken_components)
hubot_add_component_variants(SOURCE components/test_components.cpp DEFINE HUBOT_TEST_COMPONENT
  DIR ${HUBOT_TEST_COMPONENT_DIR} OUT good_targets
  VARIANTS 1:test_talker 2:test_listener 3:test_commander 4:test_faulty 5:test_rt_talker)
hubot_add_component_variants(SOURCE broken/broken_plugins.cpp DEFINE BROKEN_KIND
  DIR ${HUBOT_BROKEN_COMPONENT_DIR} OUT broken_targets
  VARIANTS 1:broken_nosymbol 2:broken_misnamed 3:broken_abi 4:broken_undefined)

# Drivers of a test kind for the catalog's driver loading: libhubot_testkind_<name>.so.
set(HUBOT_TEST_DRIVER_KIND_DIR ${CMAKE_CURRENT_BINARY_DIR}/testkind_drivers)
set(test_driver_targets "")
foreach(entry 1:good 2:other 3:nospec)
  string(REPLACE ":" ";" parts ${entry})
  list(GET parts 0 n)
  list(GET parts 1 name)
  add_library(hubot_testkind_${name} MODULE broken/test_drivers.cpp)
  target_compile_definitions(hubot_testkind_${name} PRIVATE DRIVER_KIND=${n})
  target_link_libraries(hubot_testkind_${name} PRIVATE hubot::runtime hubot_warnings)
  set_target_properties(hubot_testkind_${name} PROPERTIES OUTPUT_NAME hubot_testkind_${name}
    LIBRARY_OUTPUT_DIRECTORY ${HUBOT_TEST_DRIVER_KIND_DIR} CXX_VISIBILITY_PRESET hidden)
  list(APPEND test_driver_targets hubot_testkind_${name})
endforeach()

# hubot_test_main: link it (instead of gtest_main) and depend on hubot_test_fixtures.
add_library(hubot_test_main STATIC test_main.cpp)
target_link_libraries(hubot_test_main PUBLIC GTest::gtest GTest::gmock hubot::testing)
target_compile_definitions(hubot_test_main PUBLIC
  HUBOT_TEST_COMPONENT_DIR="${HUBOT_TEST_COMPONENT_DIR}"
  HUBOT_BROKEN_COMPONENT_DIR="${HUBOT_BROKEN_COMPONENT_DIR}"
  HUBOT_TEST_DRIVER_KIND_DIR="${HUBOT_TEST_DRIVER_KIND_DIR}"
  HUBOT_TEST_GRAPHS="${CMAKE_CURRENT_SOURCE_DIR}/graphs"
  HUBOT_LAUNCH_CONFIGS="${PROJECT_SOURCE_DIR}/launch_configs"
  HUBOT_BIN="$<TARGET_FILE:hubot>")
add_custom_target(hubot_test_fixtures)
add_dependencies(hubot_test_fixtures hubot ${good_targets} ${broken_targets} ${test_driver_targets} hubot_component_motion_generator
                 hubot_component_motion_monitor hubot_component_recorder hubot_component_player)

foreach(name graph plugin runtime harness local_bus)
  hubot_test(${name}_test SOURCES ${name}_test.cpp LIBS hubot_test_main
             DEPENDS hubot_test_fixtures LABELS runtime)
endforeach()

# A loop's log and the real-time guard on a loop (replaces operator new and the pthread locks).
hubot_test(loop_log_test SOURCES loop_log_test.cpp LIBS hubot_test_main hubot_testing_allocations
           DEPENDS hubot_test_fixtures COUNTS_ALLOCATIONS LABELS runtime)

# Dataflow threads: the components of one thread feed each other on it (and the guard on it).
hubot_test(dataflow_test SOURCES dataflow_test.cpp LIBS hubot_test_main hubot_testing_allocations
           DEPENDS hubot_test_fixtures COUNTS_ALLOCATIONS LABELS runtime)

# The executor's core alone: no DDS, no runtime library.
hubot_test(executor_test SOURCES executor_test.cpp LIBS hubot_executor GTest::gtest_main Threads::Threads LABELS threads)
