# The simulated Raven II: speaks the robot's ITP link, over UDP or an in-process link.
hubot_add_component(sim_raven SOURCES sim_raven_component.cpp LIBS hubot_raven)

if(HUBOT_BUILD_TESTS)
  hubot_test(sim_raven_component_test LIBS hubot_raven hubot::testing GTest::gmock GTest::gtest_main
             DEPENDS hubot_component_sim_raven hubot_component_raven_bridge LABELS realtime
             REAL_TIME)
  hubot_test(sim_raven_allocation_test LIBS hubot_raven hubot::testing hubot::testing_allocations GTest::gtest_main
             DEPENDS hubot_component_sim_raven LABELS allocations
             REAL_TIME)
endif()
