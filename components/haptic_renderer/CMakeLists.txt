# The haptic renderer and its device drivers. A driver is a MODULE library
# libhubot_haptic_<name>.so next to the components (see include/hubot/haptics/device.hpp).
find_package(Eigen3 3.3 REQUIRED NO_MODULE)

hubot_add_component(haptic_renderer SOURCES renderer_component.cpp device_loader.cpp LIBS hubot_execution ${CMAKE_DL_LIBS})
target_include_directories(hubot_component_haptic_renderer PRIVATE include)

add_library(hubot_haptic_sim_touch MODULE sim_touch.cpp)
target_include_directories(hubot_haptic_sim_touch PRIVATE include)
target_link_libraries(hubot_haptic_sim_touch PRIVATE Eigen3::Eigen hubot_warnings)
set_target_properties(hubot_haptic_sim_touch PROPERTIES
  OUTPUT_NAME hubot_haptic_sim_touch LIBRARY_OUTPUT_DIRECTORY ${HUBOT_COMPONENT_DIR}
  CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
add_dependencies(hubot_component_haptic_renderer hubot_haptic_sim_touch)

if(HUBOT_BUILD_TESTS)
  add_executable(renderer_component_test test/renderer_component_test.cpp)
  target_link_libraries(renderer_component_test PRIVATE hubot::testing GTest::gtest_main GTest::gmock Eigen3::Eigen hubot_warnings)
  add_dependencies(renderer_component_test hubot_component_haptic_renderer hubot_haptic_sim_touch)
  gtest_discover_tests(renderer_component_test DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
  add_executable(renderer_allocation_test test/renderer_allocation_test.cpp)
  target_link_libraries(renderer_allocation_test PRIVATE hubot::testing GTest::gtest_main hubot_warnings)
  target_compile_options(renderer_allocation_test PRIVATE -Wno-mismatched-new-delete)  # operator new is replaced with malloc
  add_dependencies(renderer_allocation_test hubot_component_haptic_renderer hubot_haptic_sim_touch)
  gtest_discover_tests(renderer_allocation_test DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
endif()

if(HUBOT_BUILD_TESTS)
  add_executable(sim_touch_test test/sim_touch_test.cpp device_loader.cpp)
  target_include_directories(sim_touch_test PRIVATE include)
  target_link_libraries(sim_touch_test PRIVATE GTest::gtest_main GTest::gmock Eigen3::Eigen ${CMAKE_DL_LIBS} hubot_warnings)
  target_compile_definitions(sim_touch_test PRIVATE HUBOT_DRIVER_DIR="${HUBOT_COMPONENT_DIR}")
  add_dependencies(sim_touch_test hubot_haptic_sim_touch)
  gtest_discover_tests(sim_touch_test DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
endif()
