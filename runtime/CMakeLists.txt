# The component runtime: plugins, graphs, the DDS session, the executor and process.

# The executor's core (strand, timers) with no DDS, unit-tested alone.
add_library(hubot_executor OBJECT src/strand.cpp src/timers.cpp)
target_link_libraries(hubot_executor PUBLIC hubot_core PRIVATE hubot_warnings)

add_library(hubot_runtime SHARED
  src/component.cpp
  src/qos.cpp
  src/catalog.cpp
  src/graph.cpp
  src/graph_load.cpp
  src/graph_resolve.cpp
  src/graph_check.cpp
  src/graph_hosts.cpp
  src/dds.cpp
  src/dds_network.cpp
  src/local_bus.cpp
  src/process.cpp
  src/host.cpp
  src/context.cpp
  src/loop_log.cpp
  src/summary.cpp
  src/parameters.cpp
  src/launch_notices.cpp
  src/introspection.cpp)
add_library(hubot::runtime ALIAS hubot_runtime)
target_include_directories(hubot_runtime PUBLIC include)
target_link_libraries(hubot_runtime
  PUBLIC hubot_core hubot_rig_file hubot_msgs hubot_idl yaml-cpp fmt::fmt
  PRIVATE hubot_executor hubot_warnings fastrtps spdlog::spdlog ${CMAKE_DL_LIBS} Threads::Threads)
target_compile_definitions(hubot_runtime PRIVATE HUBOT_BUILD_COMPONENT_DIR="${HUBOT_COMPONENT_DIR}")

add_subdirectory(testing)
if(HUBOT_BUILD_TESTS)
  add_subdirectory(test)
endif()
