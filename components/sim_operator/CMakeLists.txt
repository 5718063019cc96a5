hubot_add_component(sim_operator SOURCES sim_operator.cpp LIBS hubot_execution hubot_learning)

if(HUBOT_BUILD_TESTS)
  add_executable(sim_operator_test test/sim_operator_test.cpp)
  target_link_libraries(sim_operator_test PRIVATE hubot::testing GTest::gtest_main GTest::gmock hubot_warnings)
  add_dependencies(sim_operator_test hubot_component_sim_operator)
  gtest_discover_tests(sim_operator_test DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
endif()
