# The whole system through the hubot application: graphs launched, rigs run, recordings made,
# models learned, trials compared.
hubot_test(cli_test SOURCES cli_test.cpp cli_bag_test.cpp cli_rig_test.cpp cli_files_test.cpp cli_launch_test.cpp LIBS hubot_test_main hubot_bag hubot_learning
           DEFINES HUBOT_TEST_DATA="${PROJECT_SOURCE_DIR}/tests/data" HUBOT_TEST_DRIVER_DIR="${CMAKE_BINARY_DIR}/test_drivers"
           DEPENDS hubot_test_fixtures hubot_haptic_openhaptics_shim)
# The rig on the wall clock through the application: refusals live, two hosts through the
# discovery server. A whole graph in real time: one at a time with the others that run one, and
# nothing else beside it on the two cores (REAL_TIME).
hubot_test(live_rig_test SOURCES live_rig_test.cpp LIBS hubot_test_main hubot_bag yaml-cpp
           REAL_TIME
           DEPENDS hubot_test_fixtures)
# The simulated user study through the application (its figures need python3-matplotlib, from setup.sh).
hubot_test(study_cli_test SOURCES study_cli_test.cpp LIBS hubot_test_main yaml-cpp DEPENDS hubot_test_fixtures)

# No include runs up the layer order, and every component is named by the rule
# (docs/architecture.md); the self-test plants violations
# in a scratch tree and requires each to be reported.
add_test(NAME LayerOrder.NoIncludeRunsUpALayer
         COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/check_layers.py ${PROJECT_SOURCE_DIR})
add_test(NAME LayerOrder.PlantedViolationsAreReported
         COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/check_layers.py --self-test)
set_tests_properties(LayerOrder.NoIncludeRunsUpALayer LayerOrder.PlantedViolationsAreReported PROPERTIES TIMEOUT 60)

# Every C++ source as clang-format leaves it (.clang-format); the self-test plants a
# misformatted file in a scratch tree and requires it to be named.
add_test(NAME Format.EverySourceIsAsClangFormatLeavesIt
         COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/check_format.py ${PROJECT_SOURCE_DIR})
add_test(NAME Format.AMisformattedFileIsNamed
         COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/check_format.py --self-test)
set_tests_properties(Format.EverySourceIsAsClangFormatLeavesIt Format.AMisformattedFileIsNamed PROPERTIES TIMEOUT 120)

# Vision and calibration through the hubot application, end to end in simulation.
hubot_test(vision_cli_test SOURCES vision_cli_test.cpp LIBS hubot_test_main hubot_vision hubot_rig_file opencv_imgcodecs opencv_imgproc
           DEPENDS hubot_test_fixtures hubot_component_sim_camera hubot_component_vision)

# The loop closed on the simulated rig: demonstrations seen by the endoscope, learned, then a
# trial with the sites moved.
hubot_test(vision_loop_test SOURCES vision_loop_test.cpp LIBS hubot_test_main hubot_bag hubot_learning yaml-cpp
           DEPENDS hubot_test_fixtures hubot_component_sim_camera hubot_component_vision hubot_component_sim_operator
                   hubot_component_sim_raven hubot_component_raven_bridge hubot_component_arbiter hubot_component_learner
                   hubot_component_haptic_renderer)

# The rig on two machines: two network namespaces joined by a link of the test's own (faults:
# delay, loss, cuts), the vision host's part in one and the console's in the other. Skipped,
# with the reason, where namespaces cannot be made (needs root).
add_executable(hubot_test_link netns/link.cpp)
target_link_libraries(hubot_test_link PRIVATE hubot_warnings)
hubot_test(two_hosts_test SOURCES netns/two_hosts_test.cpp LIBS hubot_test_main hubot_bag hubot_learning yaml-cpp
           DEFINES HUBOT_TEST_LINK="$<TARGET_FILE:hubot_test_link>" LABELS netns
           REAL_TIME
           DEPENDS hubot_test_link hubot_test_fixtures hubot_component_sim_camera hubot_component_vision
                   hubot_component_sim_operator hubot_component_sim_raven hubot_component_raven_bridge
                   hubot_component_arbiter hubot_component_learner hubot_component_haptic_renderer
                   hubot_component_recorder)

# A second DDS vendor on the far host: Cyclone DDS's own idlc on Hubot's IDL files, and a
# subscriber built with it (Debian's cyclonedds-dev and cyclonedds-tools).
enable_language(C)
find_package(CycloneDDS REQUIRED)
idlc_generate(TARGET hubot_cyclone_types FILES ${PROJECT_SOURCE_DIR}/idl/common.idl ${PROJECT_SOURCE_DIR}/idl/robot.idl
              ${PROJECT_SOURCE_DIR}/idl/vision.idl)
add_executable(hubot_cyclone_listener netns/cyclone_listener.c)
target_link_libraries(hubot_cyclone_listener PRIVATE hubot_cyclone_types CycloneDDS::ddsc)
add_dependencies(two_hosts_test hubot_cyclone_listener)
target_compile_definitions(two_hosts_test PRIVATE HUBOT_CYCLONE_LISTENER="$<TARGET_FILE:hubot_cyclone_listener>")

# DDS Security on the simulated rig: keys from the graph, intruders refused by Fast DDS itself.
hubot_test(security_test SOURCES security_test.cpp LIBS hubot_test_main hubot_security yaml-cpp
           REAL_TIME
           DEPENDS hubot_test_fixtures hubot_component_sim_camera hubot_component_vision hubot_component_sim_operator
                   hubot_component_sim_raven hubot_component_raven_bridge hubot_component_arbiter hubot_component_learner
                   hubot_component_haptic_renderer hubot_component_recorder hubot_component_motion_generator)

# The friction a new user met, each item as it was tried (issue 18).
hubot_test(friction_test SOURCES friction_test.cpp LIBS hubot_test_main hubot_bag yaml-cpp DEFINES HUBOT_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
           DEPENDS hubot_test_fixtures hubot_component_sim_operator hubot_component_sim_raven hubot_component_raven_bridge
                   hubot_component_arbiter hubot_component_learner hubot_component_haptic_renderer)

# A running graph inspected as a ROS 2 user would: nodes, parameters, topics (issue 18).
hubot_test(introspection_test SOURCES introspection_test.cpp LIBS hubot_test_main
           REAL_TIME
           DEPENDS hubot_test_fixtures hubot_component_sim_operator hubot_component_sim_raven hubot_component_raven_bridge
                   hubot_component_arbiter hubot_component_learner hubot_component_haptic_renderer
                   hubot_component_recorder hubot_component_motion_generator)

# The live view read by Foxglove's official WebSocket client and OMG IDL decoder (npm).
hubot_test(live_view_test SOURCES live_view_test.cpp LIBS hubot_test_main nlohmann_json::nlohmann_json FIXTURES npm_clients
           REAL_TIME  # two of its cases run the rig in real time
           DEFINES HUBOT_FOXGLOVE_CLIENT="${HUBOT_NPM_DIR}/watch.mjs"
           DEPENDS hubot_test_fixtures hubot_component_foxglove_bridge)

# The 3-D scene of a recorded trial, read with Foxglove's own schema definitions (npm).
hubot_test(scene_test SOURCES scene_test.cpp LIBS hubot_test_main nlohmann_json::nlohmann_json FIXTURES npm_clients
           DEFINES HUBOT_READ_SCENE="${HUBOT_NPM_DIR}/read_scene.mjs"
           DEPENDS hubot_test_fixtures hubot_component_scene hubot_component_sim_camera hubot_component_vision
                   hubot_component_sim_operator hubot_component_sim_raven hubot_component_raven_bridge
                   hubot_component_arbiter hubot_component_learner hubot_component_haptic_renderer
                   hubot_component_recorder)

# A launch that survives its helpers: process policies, start-up handshakes, session names.
hubot_test(launch_faults_test SOURCES launch_faults_test.cpp LIBS hubot_test_main DEPENDS hubot_test_fixtures)
# The fault rehearsal of the rig's process split: each process killed mid-trial (real time).
hubot_test(fault_rehearsal_test SOURCES fault_rehearsal_test.cpp LIBS hubot_test_main hubot_bag yaml-cpp REAL_TIME
           DEPENDS hubot_test_fixtures)
