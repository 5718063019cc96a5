# The learned model as the execution phase takes it (the one place learning's types become
# execution's; the pure libraries use neither other): for this component, the command line
# and the benchmark.
add_library(hubot_execution_learned SHARED learned/src/learned_path.cpp)
target_include_directories(hubot_execution_learned PUBLIC learned/include)
target_link_libraries(hubot_execution_learned PUBLIC hubot_execution hubot_learning PRIVATE hubot_warnings)

hubot_add_component(arbiter SOURCES arbiter_component.cpp LIBS hubot_execution_learned)

if(HUBOT_BUILD_TESTS)
  # The forward algorithm on fitted CHMMs, and the arbiter on a task with either estimator (the
  # task and its properties are the execution library's test fixtures).
  foreach(name arbiter_progress_forward arbiter_progress)
    hubot_test(${name}_test LIBS hubot_execution_learned GTest::gtest_main GTest::gmock LABELS unit)
    target_include_directories(${name}_test PRIVATE ${PROJECT_SOURCE_DIR}/libs/execution/test)
  endforeach()
  hubot_test(arbiter_component_test LIBS hubot::testing GTest::gtest_main GTest::gmock
             DEPENDS hubot_component_arbiter LABELS realtime)
  hubot_test(arbiter_allocation_test LIBS hubot::testing hubot::testing_allocations hubot_learning GTest::gtest_main
             DEPENDS hubot_component_arbiter LABELS allocations
             REAL_TIME)
endif()
