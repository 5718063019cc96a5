hubot_add_component(sim_camera SOURCES sim_camera_component.cpp LIBS hubot_vision opencv_imgcodecs)

if(HUBOT_BUILD_TESTS)
  hubot_test(sim_camera_component_test LIBS hubot_vision hubot::testing GTest::gmock GTest::gtest_main
             DEPENDS hubot_component_sim_camera)
endif()
