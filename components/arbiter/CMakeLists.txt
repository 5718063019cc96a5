hubot_add_component(arbiter SOURCES arbiter_component.cpp LIBS hubot_execution_learned)

if(HUBOT_BUILD_TESTS)
  hubot_test(arbiter_component_test LIBS hubot::testing GTest::gtest_main GTest::gmock
             DEPENDS hubot_component_arbiter LABELS realtime)
  hubot_test(arbiter_allocation_test LIBS hubot::testing hubot::testing_allocations hubot_learning GTest::gtest_main
             DEPENDS hubot_component_arbiter LABELS allocations
             REAL_TIME)
endif()
