# Header-only pieces every layer shares (no DDS, no Eigen): files, YAML checks, histograms,
# the rig's envelope.
add_library(hubot_core INTERFACE)
target_include_directories(hubot_core INTERFACE include)

if(HUBOT_BUILD_TESTS)
  hubot_test(mailbox_test LIBS hubot_core GTest::gtest_main Threads::Threads LABELS threads)
endif()
