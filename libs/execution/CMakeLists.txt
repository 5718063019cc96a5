# The execution phase as a plain C++/Eigen library (no DDS): the windowed path search, the
# forbidden-region force law, the collaboration modes, master → robot teleoperation. The
# arbiter and haptic_renderer components are thin layers on it.
find_package(Eigen3 3.3 REQUIRED NO_MODULE)

add_library(hubot_execution SHARED src/guidance.cpp src/progress.cpp src/progress_forward.cpp src/modes.cpp src/teleop.cpp src/arbiter.cpp src/process_alarms.cpp)
add_library(hubot::execution ALIAS hubot_execution)
target_include_directories(hubot_execution PUBLIC include)
target_link_libraries(hubot_execution PUBLIC Eigen3::Eigen hubot_core hubot_haptics PRIVATE hubot_warnings)

if(HUBOT_BUILD_TESTS)
  foreach(name guidance progress modes teleop arbiter process_alarms)
    hubot_test(${name}_test LIBS hubot_execution GTest::gtest_main GTest::gmock LABELS unit)
  endforeach()
  hubot_test(haptic_guide_test LIBS hubot_execution hubot_testing_allocations GTest::gtest_main COUNTS_ALLOCATIONS LABELS unit)
  hubot_test(arbiter_events_test LIBS hubot_execution hubot_testing_allocations GTest::gtest_main COUNTS_ALLOCATIONS LABELS unit)
endif()
