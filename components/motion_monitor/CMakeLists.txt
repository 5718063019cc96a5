hubot_add_component(motion_monitor SOURCES motion_monitor_component.cpp)

if(HUBOT_BUILD_TESTS)
  hubot_test(motion_monitor_component_test LIBS hubot::testing GTest::gtest_main DEPENDS hubot_component_motion_monitor)
endif()
