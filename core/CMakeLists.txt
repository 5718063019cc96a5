# Header-only pieces every layer shares (no DDS): files, YAML checks, histograms, the rig and
# its envelope, the mailbox, and an arm's pose and step (plain Eigen, pose.hpp); and the rig
# file's reader (hubot_rig_file, yaml-cpp).
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
add_library(hubot_core INTERFACE)
target_include_directories(hubot_core INTERFACE include)
target_link_libraries(hubot_core INTERFACE Eigen3::Eigen)

add_library(hubot_rig_file SHARED src/rig_file.cpp)
target_link_libraries(hubot_rig_file PUBLIC hubot_core PRIVATE yaml-cpp hubot_warnings)

if(HUBOT_BUILD_TESTS)
  hubot_test(mailbox_test LIBS hubot_core GTest::gtest_main Threads::Threads LABELS threads)
  hubot_test(triple_buffer_test LIBS hubot_core GTest::gtest_main Threads::Threads LABELS threads)
  hubot_test(output_folder_test LIBS hubot_core GTest::gtest_main LABELS unit)
  hubot_test(rig_file_test LIBS hubot_rig_file GTest::gtest_main LABELS unit
             DEFINES HUBOT_RIGS="${PROJECT_SOURCE_DIR}/launch_configs/rigs")
endif()
