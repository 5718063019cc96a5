# The fake-publisher test harness, for component tests.
add_library(hubot_testing SHARED harness.cpp)
add_library(hubot::testing ALIAS hubot_testing)
target_include_directories(hubot_testing PUBLIC include)
target_link_libraries(hubot_testing PUBLIC hubot::runtime PRIVATE hubot_warnings fastrtps)

