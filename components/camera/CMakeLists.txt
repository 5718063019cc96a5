hubot_add_component(camera SOURCES camera_component.cpp LIBS hubot_vision opencv_videoio opencv_imgcodecs)

if(HUBOT_BUILD_TESTS)
  hubot_test(camera_component_test LIBS hubot_vision hubot::testing opencv_videoio opencv_imgcodecs opencv_imgproc GTest::gmock GTest::gtest_main
             DEPENDS hubot_component_camera hubot_component_vision)
endif()
