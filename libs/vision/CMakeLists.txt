# Vision as a plain C++ library over OpenCV and Eigen (no DDS): calibration files, stereo
# geometry, coloured-marker detection, landmark tracking, hand–eye and stereo calibration, the
# path overlay and the simulated endoscope's renderer.
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc calib3d imgcodecs videoio)

add_library(hubot_vision SHARED
  src/calibration.cpp
  src/stereo.cpp
  src/markers.cpp
  src/tracker.cpp
  src/hand_eye_fit.cpp
  src/stereo_calibrate.cpp
  src/overlay.cpp
  src/render.cpp
  src/simulated_endoscope.cpp
  src/image_codec.cpp)
add_library(hubot::vision ALIAS hubot_vision)
target_include_directories(hubot_vision PUBLIC include)
target_link_libraries(hubot_vision PUBLIC Eigen3::Eigen hubot_core opencv_core PRIVATE opencv_imgproc opencv_calib3d opencv_imgcodecs hubot_warnings)

if(HUBOT_BUILD_TESTS)
  hubot_test(vision_test LIBS hubot_vision opencv_imgproc opencv_imgcodecs GTest::gtest_main GTest::gmock LABELS unit)
endif()
