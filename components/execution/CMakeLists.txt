# The execution phase as a plain C++/Eigen library (no DDS): the windowed path search, the
# forbidden-region force law, the collaboration modes, master → robot teleoperation. The
# arbiter and haptic_renderer components are thin layers on it.
find_package(Eigen3 3.3 REQUIRED NO_MODULE)

add_library(hubot_execution SHARED src/guidance.cpp src/modes.cpp src/teleop.cpp src/arbiter.cpp)
add_library(hubot::execution ALIAS hubot_execution)
target_include_directories(hubot_execution PUBLIC include)
target_link_libraries(hubot_execution PUBLIC Eigen3::Eigen hubot_core PRIVATE hubot_warnings)

if(HUBOT_BUILD_TESTS)
  foreach(name guidance modes teleop arbiter)
    add_executable(${name}_test test/${name}_test.cpp)
    target_link_libraries(${name}_test PRIVATE hubot_execution GTest::gtest_main GTest::gmock hubot_warnings)
    gtest_discover_tests(${name}_test DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
  endforeach()
  # Counts operator new, which GCC's mismatched-new-delete check cannot follow.
  add_executable(haptic_guide_test test/haptic_guide_test.cpp)
  target_link_libraries(haptic_guide_test PRIVATE hubot_execution GTest::gtest_main hubot_warnings)
  target_compile_options(haptic_guide_test PRIVATE -Wno-mismatched-new-delete)
  gtest_discover_tests(haptic_guide_test DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
endif()
