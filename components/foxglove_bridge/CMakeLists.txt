# The Foxglove WebSocket bridge: a thin adapter on libhubot_live.
hubot_add_component(foxglove_bridge SOURCES foxglove_bridge.cpp LIBS hubot_live)
