# The live view: the Foxglove WebSocket protocol's server side as plain C++ (no DDS). The
# foxglove_bridge component and `hubot view` put the graph's topics on it.
find_package(nlohmann_json REQUIRED)
add_library(hubot_live SHARED src/protocol.cpp src/server.cpp)
add_library(hubot::live ALIAS hubot_live)
target_include_directories(hubot_live PUBLIC include)
find_package(Threads REQUIRED)
target_link_libraries(hubot_live PRIVATE nlohmann_json::nlohmann_json Threads::Threads hubot_warnings)

if(HUBOT_BUILD_TESTS)
  hubot_test(live_protocol_test SOURCES test/protocol_test.cpp LIBS hubot_live nlohmann_json::nlohmann_json GTest::gmock
             GTest::gtest_main LABELS unit)
  hubot_test(live_server_test SOURCES test/server_test.cpp LIBS hubot_live nlohmann_json::nlohmann_json GTest::gmock
             GTest::gtest_main Threads::Threads LABELS runtime)
endif()
