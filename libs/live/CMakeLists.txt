# The live view: the Foxglove WebSocket protocol's server side as plain C++ (no DDS). The
# foxglove_bridge component and `hubot view` put the graph's topics on it.
# Debian's websocketpp (0.8.2) does not parse as C++20 (template-ids on its constructors): the
# transport, and the test client that includes it, are built as C++17.
add_library(hubot_live_transport OBJECT src/server.cpp)
target_include_directories(hubot_live_transport PUBLIC include)
set_target_properties(hubot_live_transport PROPERTIES CXX_STANDARD 17)
target_link_libraries(hubot_live_transport PRIVATE hubot_warnings)
# ThreadSanitizer does not model the fences asio puts around a handler's completion (GCC says so,
# -Wtsan); asio's scheduler hands handlers over under a mutex, which it does model. Under TSan the
# fences are left out (ASIO_DISABLE_FENCED_BLOCK), so what it checks is the locking.
if(HUBOT_SANITIZE MATCHES "thread")
  set(hubot_live_tsan ASIO_DISABLE_FENCED_BLOCK)
endif()
target_compile_definitions(hubot_live_transport PRIVATE ${hubot_live_tsan})
add_library(hubot_live SHARED src/protocol.cpp $<TARGET_OBJECTS:hubot_live_transport>)
add_library(hubot::live ALIAS hubot_live)
target_include_directories(hubot_live PUBLIC include)
target_link_libraries(hubot_live PRIVATE nlohmann_json::nlohmann_json Threads::Threads hubot_warnings)

if(HUBOT_BUILD_TESTS)
  hubot_test(live_protocol_test SOURCES test/protocol_test.cpp LIBS hubot_live nlohmann_json::nlohmann_json GTest::gmock
             GTest::gtest_main LABELS unit)
  hubot_test(live_server_test SOURCES test/server_test.cpp LIBS hubot_live nlohmann_json::nlohmann_json GTest::gmock
             GTest::gtest_main Threads::Threads LABELS runtime)
  set_target_properties(live_server_test PROPERTIES CXX_STANDARD 17)
  target_compile_definitions(live_server_test PRIVATE ${hubot_live_tsan})
endif()
