# The player component: a thin adapter on libhubot_bag.
hubot_add_component(player SOURCES player_component.cpp LIBS hubot_bag)

if(HUBOT_BUILD_TESTS)
  hubot_test(player_component_test LIBS hubot_test_main hubot_bag DEPENDS hubot_test_fixtures)
endif()
