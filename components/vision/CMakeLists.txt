hubot_add_component(vision SOURCES vision_component.cpp LIBS hubot_vision)

if(HUBOT_BUILD_TESTS)
  hubot_test(vision_component_test LIBS hubot_vision hubot::testing opencv_imgcodecs GTest::gmock GTest::gtest_main
             DEPENDS hubot_component_vision hubot_component_sim_camera)
endif()
