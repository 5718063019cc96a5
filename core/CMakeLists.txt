# Header-only pieces every layer shares (no DDS, no Eigen): files, YAML checks, histograms,
# the rig's envelope.
add_library(hubot_core INTERFACE)
target_include_directories(hubot_core INTERFACE include)
