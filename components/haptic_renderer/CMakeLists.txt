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
  hubot_test(renderer_component_test LIBS hubot::testing GTest::gtest_main GTest::gmock Eigen3::Eigen
             DEPENDS hubot_component_haptic_renderer hubot_haptic_sim_touch LABELS realtime)
  hubot_test(renderer_allocation_test LIBS hubot::testing hubot::testing_allocations GTest::gtest_main
             DEPENDS hubot_component_haptic_renderer hubot_haptic_sim_touch LABELS allocations
             REAL_TIME)
  hubot_test(sim_touch_test SOURCES test/sim_touch_test.cpp device_loader.cpp
             LIBS GTest::gtest_main GTest::gmock Eigen3::Eigen ${CMAKE_DL_LIBS}
             DEFINES HUBOT_DRIVER_DIR="${HUBOT_COMPONENT_DIR}" DEPENDS hubot_haptic_sim_touch)
  target_include_directories(sim_touch_test PRIVATE include)
endif()
