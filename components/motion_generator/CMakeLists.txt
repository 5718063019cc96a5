hubot_add_component(motion_generator SOURCES motion_generator_component.cpp)

if(HUBOT_BUILD_TESTS)
  hubot_test(motion_generator_component_test LIBS hubot::testing GTest::gtest_main DEPENDS hubot_component_motion_generator)
endif()
