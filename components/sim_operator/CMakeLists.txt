hubot_add_component(sim_operator SOURCES sim_operator_component.cpp LIBS hubot_execution hubot_learning hubot_study)

if(HUBOT_BUILD_TESTS)
  hubot_test(sim_operator_component_test LIBS hubot::testing GTest::gtest_main GTest::gmock
             DEPENDS hubot_component_sim_operator)
endif()
