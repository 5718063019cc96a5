# The hubot application: on top of every layer.
find_package(fmt REQUIRED)
add_executable(hubot main.cpp command_line.cpp command_line_live.cpp command_line_files.cpp options.cpp graph_cmd.cpp launch_cmd.cpp topic_cmd.cpp learn_cmd.cpp trial_cmd.cpp progress_cmd.cpp bag_cmd.cpp recording_demo.cpp vision_cmd.cpp security_cmd.cpp study_cmd.cpp study_report.cpp complete_cmd.cpp view_cmd.cpp node_cmd.cpp pedals_cmd.cpp)
target_link_libraries(hubot PRIVATE hubot::runtime hubot_bag hubot_learning hubot_execution_learned hubot_vision hubot_security hubot_study hubot_pedals nlohmann_json::nlohmann_json opencv_imgcodecs fmt::fmt hubot_warnings CLI11::CLI11)
target_compile_definitions(hubot PRIVATE HUBOT_VERSION="${PROJECT_VERSION}" HUBOT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
