# The haptic masters as plain C++/Eigen (no DDS): the master reading and its faults, the device
# interface a driver implements, and the simulated Touch pair's physics. The haptic_renderer
# loads drivers (its own ABI, components/haptic_renderer/include/hubot/haptic_renderer/driver.hpp).
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
add_library(hubot_haptics STATIC src/device.cpp src/sim_touch.cpp)
target_include_directories(hubot_haptics PUBLIC include)
target_link_libraries(hubot_haptics PUBLIC hubot_core Eigen3::Eigen PRIVATE hubot_warnings)

if(HUBOT_BUILD_TESTS)
  hubot_test(sim_touch_test LIBS hubot_haptics GTest::gtest_main LABELS unit)
endif()
