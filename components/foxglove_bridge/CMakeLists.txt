# The Foxglove WebSocket bridge: a thin adapter on libhubot_live.
hubot_add_component(foxglove_bridge SOURCES foxglove_bridge_component.cpp LIBS hubot_live)

if(HUBOT_BUILD_TESTS)
  hubot_test(foxglove_bridge_component_test LIBS hubot::testing nlohmann_json::nlohmann_json GTest::gmock GTest::gtest_main
             DEPENDS hubot_component_foxglove_bridge LABELS realtime)
endif()
