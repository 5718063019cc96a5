hubot_add_component(scene SOURCES scene_component.cpp LIBS hubot_execution hubot_vision)

if(HUBOT_BUILD_TESTS)
  hubot_test(scene_component_test LIBS hubot::testing hubot_execution hubot_vision GTest::gmock GTest::gtest_main
             DEPENDS hubot_component_scene)
endif()
