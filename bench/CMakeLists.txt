# Benchmarks: executables that measure, never timed tests.
set(HUBOT_BENCH_COMPONENT_DIR ${CMAKE_CURRENT_BINARY_DIR}/bench_components)
hubot_add_component_variants(SOURCE bench_components.cpp DEFINE HUBOT_BENCH_COMPONENT
  DIR ${HUBOT_BENCH_COMPONENT_DIR} VARIANTS 1:bench_source 2:bench_sink)

add_executable(hubot_latency_bench latency_bench.cpp)
target_link_libraries(hubot_latency_bench PRIVATE hubot::runtime fastrtps hubot_warnings)
target_compile_definitions(hubot_latency_bench PRIVATE
  HUBOT_BENCH_COMPONENT_DIR="${HUBOT_BENCH_COMPONENT_DIR}")
add_dependencies(hubot_latency_bench hubot_component_bench_source hubot_component_bench_sink)

add_executable(hubot_learning_bench learning_bench.cpp)
target_link_libraries(hubot_learning_bench PRIVATE hubot_learning hubot_warnings)
target_include_directories(hubot_learning_bench PRIVATE ${PROJECT_SOURCE_DIR}/components/learner/test)
target_compile_definitions(hubot_learning_bench PRIVATE
  HUBOT_POMEGRANATE_SCRIPT="${PROJECT_SOURCE_DIR}/components/learner/test/reference/pomegranate_em.py")

add_executable(hubot_generalization_bench generalization_bench.cpp)
target_link_libraries(hubot_generalization_bench PRIVATE hubot_learning hubot_warnings)

add_executable(hubot_bag_bench bag_bench.cpp)
target_link_libraries(hubot_bag_bench PRIVATE hubot_bag hubot_warnings)

add_executable(hubot_rig_load_bench rig_load_bench.cpp)
target_link_libraries(hubot_rig_load_bench PRIVATE hubot::runtime hubot_bag hubot_warnings)
target_compile_definitions(hubot_rig_load_bench PRIVATE HUBOT_BIN="$<TARGET_FILE:hubot>")
add_dependencies(hubot_rig_load_bench hubot hubot_component_recorder)

add_executable(hubot_raven_link_bench raven_link_bench.cpp)
target_link_libraries(hubot_raven_link_bench PRIVATE hubot::runtime hubot_raven hubot_warnings)
add_dependencies(hubot_raven_link_bench hubot_component_sim_raven hubot_component_raven_bridge)
