hubot_add_component(pedals SOURCES pedals_component.cpp LIBS hubot_pedals)

if(HUBOT_BUILD_TESTS)
  hubot_test(pedals_component_test LIBS hubot::testing GTest::gmock GTest::gtest_main DEPENDS hubot_component_pedals)
endif()
