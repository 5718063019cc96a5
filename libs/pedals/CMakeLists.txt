# The console's foot pedals as plain C++ (no DDS): the input devices (evdev, or a named pipe of
# input_event records) and the debounced board of pedals. The pedals component and
# `hubot pedals test` go on top.
add_library(hubot_pedals STATIC src/board.cpp src/evdev.cpp)
target_include_directories(hubot_pedals PUBLIC include)
target_link_libraries(hubot_pedals PRIVATE hubot_warnings)

if(HUBOT_BUILD_TESTS)
  hubot_test(pedal_board_test LIBS hubot_pedals GTest::gtest_main LABELS unit)
endif()
