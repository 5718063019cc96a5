# The fake-publisher test harness, for component tests.
add_library(hubot_testing SHARED harness.cpp)
add_library(hubot::testing ALIAS hubot_testing)
target_include_directories(hubot_testing PUBLIC include)
target_link_libraries(hubot_testing PUBLIC hubot::runtime PRIVATE hubot_warnings fastrtps)

# Allocation counting for the real-time contract's tests: replaces operator new in the test
# program that links it (static, so that its definitions take the place of the C++ library's).
add_library(hubot_testing_allocations STATIC allocations.cpp)
add_library(hubot::testing_allocations ALIAS hubot_testing_allocations)
target_include_directories(hubot_testing_allocations PUBLIC include)
target_link_libraries(hubot_testing_allocations PRIVATE hubot_warnings)
target_compile_options(hubot_testing_allocations PRIVATE -Wno-mismatched-new-delete)
