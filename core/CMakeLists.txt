# Header-only pieces every layer shares (no DDS): files, YAML checks, histograms, the rig's
# envelope, the mailbox, and an arm's pose and step (plain Eigen, pose.hpp).
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
add_library(hubot_core INTERFACE)
target_include_directories(hubot_core INTERFACE include)
target_link_libraries(hubot_core INTERFACE Eigen3::Eigen)

if(HUBOT_BUILD_TESTS)
  hubot_test(mailbox_test LIBS hubot_core GTest::gtest_main Threads::Threads LABELS threads)
  hubot_test(output_folder_test LIBS hubot_core GTest::gtest_main LABELS unit)
endif()
