# The player component: a thin adapter on libhubot_bag.
hubot_add_component(player SOURCES player_component.cpp LIBS hubot_bag)
