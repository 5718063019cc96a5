hubot_add_component(arbiter SOURCES arbiter_component.cpp LIBS hubot_execution hubot_learning)

if(HUBOT_BUILD_TESTS)
  hubot_test(arbiter_component_test LIBS hubot::testing GTest::gtest_main GTest::gmock
             DEPENDS hubot_component_arbiter LABELS realtime)
endif()
