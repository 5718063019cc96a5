# Header-only pieces every layer shares (no DDS): files, YAML checks, histograms, the rig and
# its envelope, the mailbox, the real-time section's mark (hubot_realtime), and an arm's pose
# and step (plain Eigen, pose.hpp); the rig file's reader (hubot_rig_file, yaml-cpp); and the
# real-time contract's test counters (hubot_testing_allocations).
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
# The real-time section's mark (realtime.hpp): one thread-local, so one library for all.
add_library(hubot_realtime SHARED src/realtime.cpp)
target_include_directories(hubot_realtime PUBLIC include)
target_link_libraries(hubot_realtime PRIVATE hubot_warnings)

add_library(hubot_core INTERFACE)
target_include_directories(hubot_core INTERFACE include)
target_link_libraries(hubot_core INTERFACE Eigen3::Eigen hubot_realtime)

# Allocation counting for the real-time contract's tests: replaces operator new in the test
# program that links it (static, so that its definitions take the place of the C++ library's),
# and counts inside the real-time sections (RealtimeGuard). Here, so that the libraries' tests
# use it too.
add_library(hubot_testing_allocations STATIC testing/allocations.cpp)
add_library(hubot::testing_allocations ALIAS hubot_testing_allocations)
target_include_directories(hubot_testing_allocations PUBLIC testing/include)
target_link_libraries(hubot_testing_allocations PUBLIC hubot_realtime PRIVATE hubot_warnings ${CMAKE_DL_LIBS})
target_compile_options(hubot_testing_allocations PRIVATE -Wno-mismatched-new-delete)

# A test program's own scratch folder (hubot/core/testing/scratch.hpp): every test links it.
add_library(hubot_testing_scratch INTERFACE)
target_include_directories(hubot_testing_scratch INTERFACE testing/include)

add_library(hubot_rig_file SHARED src/rig_file.cpp)
target_link_libraries(hubot_rig_file PUBLIC hubot_core PRIVATE yaml-cpp hubot_warnings)

if(HUBOT_BUILD_TESTS)
  hubot_test(mailbox_test LIBS hubot_core GTest::gtest_main Threads::Threads LABELS threads)
  hubot_test(triple_buffer_test LIBS hubot_core GTest::gtest_main Threads::Threads LABELS threads)
  hubot_test(realtime_guard_test LIBS hubot_testing_allocations GTest::gtest_main Threads::Threads
             COUNTS_ALLOCATIONS LABELS threads)
  hubot_test(output_folder_test LIBS hubot_core GTest::gtest_main LABELS unit)
  hubot_test(rig_file_test LIBS hubot_rig_file GTest::gtest_main LABELS unit
             DEFINES HUBOT_RIGS="${PROJECT_SOURCE_DIR}/launch_configs/rigs")
endif()
