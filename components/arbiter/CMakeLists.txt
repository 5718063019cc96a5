hubot_add_component(arbiter SOURCES arbiter_component.cpp LIBS hubot_execution hubot_learning)

if(HUBOT_BUILD_TESTS)
  add_executable(arbiter_component_test test/arbiter_component_test.cpp)
  target_link_libraries(arbiter_component_test PRIVATE hubot::testing GTest::gtest_main GTest::gmock hubot_warnings)
  add_dependencies(arbiter_component_test hubot_component_arbiter)
  gtest_discover_tests(arbiter_component_test DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
endif()
