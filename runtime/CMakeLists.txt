# Header-only pieces that plain libraries (no DDS) share with the runtime.
add_library(hubot_core INTERFACE)
target_include_directories(hubot_core INTERFACE core/include)

add_library(hubot_runtime SHARED
  src/component.cpp
  src/qos.cpp
  src/catalog.cpp
  src/graph.cpp
  src/dds.cpp
  src/process.cpp)
add_library(hubot::runtime ALIAS hubot_runtime)
target_include_directories(hubot_runtime PUBLIC include)
target_link_libraries(hubot_runtime
  PUBLIC hubot_core hubot_msgs hubot_idl yaml-cpp
  PRIVATE hubot_warnings fastrtps spdlog::spdlog ${CMAKE_DL_LIBS} Threads::Threads)
target_compile_definitions(hubot_runtime PRIVATE HUBOT_BUILD_COMPONENT_DIR="${HUBOT_COMPONENT_DIR}")
find_package(Threads REQUIRED)

add_subdirectory(testing)
add_subdirectory(cli)
