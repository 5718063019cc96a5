# Benchmarks: executables that measure, never timed tests.
set(HUBOT_BENCH_COMPONENT_DIR ${CMAKE_CURRENT_BINARY_DIR}/bench_components)
foreach(entry 1:bench_source 2:bench_sink)
  string(REPLACE ":" ";" parts ${entry})
  list(GET parts 0 n)
  list(GET parts 1 name)
  add_library(hubot_component_${name} MODULE bench_components.cpp)
  target_compile_definitions(hubot_component_${name} PRIVATE HUBOT_BENCH_COMPONENT=${n})
  target_link_libraries(hubot_component_${name} PRIVATE hubot::runtime hubot_warnings)
  set_target_properties(hubot_component_${name} PROPERTIES
    LIBRARY_OUTPUT_DIRECTORY ${HUBOT_BENCH_COMPONENT_DIR} CXX_VISIBILITY_PRESET hidden)
endforeach()

add_executable(hubot_latency_bench latency_bench.cpp)
target_link_libraries(hubot_latency_bench PRIVATE hubot::runtime fastrtps hubot_warnings)
target_compile_definitions(hubot_latency_bench PRIVATE
  HUBOT_BENCH_COMPONENT_DIR="${HUBOT_BENCH_COMPONENT_DIR}")
add_dependencies(hubot_latency_bench hubot_component_bench_source hubot_component_bench_sink)
