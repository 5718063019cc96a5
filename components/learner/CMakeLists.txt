# The learner component: a thin adapter on the learning library.
hubot_add_component(learner SOURCES learner_component.cpp LIBS hubot_learning)

if(HUBOT_BUILD_TESTS)
  hubot_test(learner_component_test LIBS hubot_learning hubot::testing GTest::gtest_main GTest::gmock
             DEPENDS hubot_component_learner)
endif()
