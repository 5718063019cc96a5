# The recorder component: a thin adapter on libhubot_bag.
hubot_add_component(recorder SOURCES recorder_component.cpp LIBS hubot_bag)
target_compile_definitions(hubot_component_recorder PRIVATE HUBOT_VERSION="${PROJECT_VERSION}")

if(HUBOT_BUILD_TESTS)
  hubot_test(recorder_component_test LIBS hubot_test_main hubot_bag DEPENDS hubot_test_fixtures FIXTURES npm_clients
             DEFINES HUBOT_MCAP_READER_SCRIPT="${HUBOT_NPM_DIR}/read_mcap.mjs")
endif()
