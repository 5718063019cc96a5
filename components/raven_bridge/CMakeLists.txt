# The bridge to the Raven II: a thin adapter on the Raven link library, behind UDP or an
# in-process link.
hubot_add_component(raven_bridge SOURCES raven_bridge_component.cpp LIBS hubot_raven)

if(HUBOT_BUILD_TESTS)
  hubot_test(raven_bridge_component_test LIBS hubot_raven hubot::testing GTest::gmock GTest::gtest_main
             DEPENDS hubot_component_sim_raven hubot_component_raven_bridge LABELS realtime
             REAL_TIME)
  hubot_test(raven_bridge_allocation_test LIBS hubot_raven hubot::testing hubot::testing_allocations GTest::gtest_main
             DEPENDS hubot_component_raven_bridge LABELS allocations
             REAL_TIME)
endif()
