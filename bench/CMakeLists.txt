# Benchmarks: executables that measure, never timed tests.
set(HUBOT_BENCH_COMPONENT_DIR ${CMAKE_CURRENT_BINARY_DIR}/bench_components)
hubot_add_component_variants(SOURCE bench_components.cpp DEFINE HUBOT_BENCH_COMPONENT
  DIR ${HUBOT_BENCH_COMPONENT_DIR} VARIANTS 1:bench_source 2:bench_sink)

add_executable(hubot_latency_bench latency_bench.cpp)
target_link_libraries(hubot_latency_bench PRIVATE hubot::runtime hubot_security fastrtps hubot_warnings)
target_compile_definitions(hubot_latency_bench PRIVATE
  HUBOT_BENCH_COMPONENT_DIR="${HUBOT_BENCH_COMPONENT_DIR}")
add_dependencies(hubot_latency_bench hubot_component_bench_source hubot_component_bench_sink)

add_executable(hubot_learning_bench learning_bench.cpp)
target_link_libraries(hubot_learning_bench PRIVATE hubot_learning hubot_warnings)
target_include_directories(hubot_learning_bench PRIVATE ${PROJECT_SOURCE_DIR}/libs/learning/test)
target_compile_definitions(hubot_learning_bench PRIVATE
  HUBOT_POMEGRANATE_SCRIPT="${PROJECT_SOURCE_DIR}/libs/learning/test/reference/pomegranate_em.py")

add_executable(hubot_generalization_bench generalization_bench.cpp)
target_link_libraries(hubot_generalization_bench PRIVATE hubot_learning hubot_warnings)

find_package(ZLIB REQUIRED)
add_executable(hubot_bag_bench bag_bench.cpp)
target_link_libraries(hubot_bag_bench PRIVATE hubot_bag ZLIB::ZLIB hubot_warnings)

add_executable(hubot_rig_load_bench rig_load_bench.cpp)
target_link_libraries(hubot_rig_load_bench PRIVATE hubot::runtime hubot_bag hubot_warnings)
target_compile_definitions(hubot_rig_load_bench PRIVATE HUBOT_BIN="$<TARGET_FILE:hubot>")
add_dependencies(hubot_rig_load_bench hubot hubot_component_recorder)

add_executable(hubot_raven_link_bench raven_link_bench.cpp)
target_link_libraries(hubot_raven_link_bench PRIVATE hubot::runtime hubot_raven hubot_warnings)
add_dependencies(hubot_raven_link_bench hubot_component_sim_raven hubot_component_raven_bridge)

add_executable(hubot_execution_chain_bench execution_chain_bench.cpp)
target_link_libraries(hubot_execution_chain_bench PRIVATE hubot::runtime hubot_security fastrtps hubot_warnings)
target_compile_definitions(hubot_execution_chain_bench PRIVATE HUBOT_BIN="$<TARGET_FILE:hubot>"
  HUBOT_LAUNCH_CONFIGS="${PROJECT_SOURCE_DIR}/launch_configs"
  HUBOT_NPM_INSTALL="${PROJECT_SOURCE_DIR}/tests/npm/install.sh" HUBOT_NPM_DIR="${CMAKE_BINARY_DIR}/npm")
add_dependencies(hubot_execution_chain_bench hubot hubot_component_arbiter hubot_component_haptic_renderer
  hubot_component_sim_operator hubot_component_raven_bridge hubot_component_sim_raven hubot_component_recorder
  hubot_component_learner hubot_haptic_sim_touch hubot_component_foxglove_bridge)

add_executable(hubot_vision_bench vision_bench.cpp)
target_link_libraries(hubot_vision_bench PRIVATE hubot_vision opencv_imgproc opencv_calib3d opencv_imgcodecs hubot_warnings)

# The rig on two machines (network namespaces and the test link of tests/; needs root).
if(HUBOT_BUILD_TESTS)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
add_executable(hubot_two_hosts_bench two_hosts_bench.cpp)
target_link_libraries(hubot_two_hosts_bench PRIVATE hubot_bag hubot_idl hubot_msgs yaml-cpp Eigen3::Eigen hubot_testing_scratch hubot_warnings)
target_compile_definitions(hubot_two_hosts_bench PRIVATE HUBOT_BIN="$<TARGET_FILE:hubot>" HUBOT_TEST_LINK="$<TARGET_FILE:hubot_test_link>"
  HUBOT_LAUNCH_CONFIGS="${PROJECT_SOURCE_DIR}/launch_configs" HUBOT_BENCH_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
add_dependencies(hubot_two_hosts_bench hubot hubot_test_link hubot_component_sim_camera hubot_component_vision
  hubot_component_recorder hubot_component_arbiter hubot_component_haptic_renderer hubot_component_sim_operator
  hubot_component_raven_bridge hubot_component_sim_raven hubot_component_learner)
endif()

add_executable(hubot_study_bench study_bench.cpp)
target_link_libraries(hubot_study_bench PRIVATE hubot_warnings)
target_compile_definitions(hubot_study_bench PRIVATE HUBOT_BIN="$<TARGET_FILE:hubot>"
  HUBOT_LAUNCH_CONFIGS="${PROJECT_SOURCE_DIR}/launch_configs")
add_dependencies(hubot_study_bench hubot hubot_component_arbiter hubot_component_haptic_renderer
  hubot_component_sim_operator hubot_component_raven_bridge hubot_component_sim_raven hubot_component_recorder
  hubot_component_learner hubot_haptic_sim_touch)

add_executable(hubot_cdr_bench cdr_bench.cpp)
target_link_libraries(hubot_cdr_bench PRIVATE hubot_msgs fastrtps hubot_warnings)

add_executable(hubot_progress_bench progress_bench.cpp)
target_link_libraries(hubot_progress_bench PRIVATE hubot_execution_learned hubot_warnings)
