# The recorder component: a thin adapter on libhubot_bag.
hubot_add_component(recorder SOURCES recorder_component.cpp LIBS hubot_bag)
target_compile_definitions(hubot_component_recorder PRIVATE HUBOT_VERSION="${PROJECT_VERSION}")
