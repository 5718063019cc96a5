# The Raven II teleoperation link as a plain C++/Eigen library (no DDS): packet, sequence
# rules, frames, capped steps. The raven_bridge and sim_raven components go on top.
find_package(Eigen3 3.3 REQUIRED NO_MODULE)

add_library(hubot_raven SHARED src/itp.cpp src/sim.cpp)
add_library(hubot::raven ALIAS hubot_raven)
target_include_directories(hubot_raven PUBLIC include)
target_link_libraries(hubot_raven PUBLIC Eigen3::Eigen PRIVATE hubot_warnings)

if(HUBOT_BUILD_TESTS)
  foreach(name itp sim)
    add_executable(${name}_test test/${name}_test.cpp)
    target_link_libraries(${name}_test PRIVATE hubot_raven GTest::gtest_main hubot_warnings)
    gtest_discover_tests(${name}_test DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
  endforeach()
endif()
