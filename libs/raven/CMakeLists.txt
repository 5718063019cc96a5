# The Raven II teleoperation link as a plain C++/Eigen library (no DDS): the ITP packet,
# sequence rules, frames, capped steps, the simulated robot, UDP and in-process links. The
# raven_bridge and sim_raven components go on top.
find_package(Eigen3 3.3 REQUIRED NO_MODULE)

add_library(hubot_raven SHARED src/itp.cpp src/sim.cpp src/bridge.cpp src/udp.cpp src/local_socket.cpp)
add_library(hubot::raven ALIAS hubot_raven)
target_include_directories(hubot_raven PUBLIC include)
target_link_libraries(hubot_raven PUBLIC Eigen3::Eigen hubot_core PRIVATE hubot_warnings)

if(HUBOT_BUILD_TESTS)
  foreach(name itp sim bridge)
    hubot_test(${name}_test LIBS hubot_raven GTest::gtest_main LABELS unit)
  endforeach()
endif()

# A libFuzzer target built with clang (the rest of the build may use another compiler), run by
# CTest for a fixed number of inputs.
if(HUBOT_BUILD_TESTS)
  find_program(HUBOT_CLANGXX NAMES clang++ clang++-14)
  if(HUBOT_CLANGXX)
    set(fuzzer ${CMAKE_BINARY_DIR}/fuzz/raven_packet_fuzzer)
    set(srcs ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/packet_fuzzer.cpp ${CMAKE_CURRENT_SOURCE_DIR}/src/itp.cpp
             ${CMAKE_CURRENT_SOURCE_DIR}/src/sim.cpp ${CMAKE_CURRENT_SOURCE_DIR}/src/bridge.cpp
             ${PROJECT_SOURCE_DIR}/core/src/realtime.cpp)
    get_target_property(eigen_includes Eigen3::Eigen INTERFACE_INCLUDE_DIRECTORIES)
    add_custom_command(OUTPUT ${fuzzer}
      COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_BINARY_DIR}/fuzz
      COMMAND ${HUBOT_CLANGXX} -std=c++20 -O1 -g -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined
              -I${CMAKE_CURRENT_SOURCE_DIR}/include -I${PROJECT_SOURCE_DIR}/core/include -isystem ${eigen_includes} ${srcs} -o ${fuzzer}
      DEPENDS ${srcs} COMMENT "Building the ITP packet fuzzer with clang" VERBATIM)
    add_custom_target(raven_packet_fuzzer ALL DEPENDS ${fuzzer})
    add_test(NAME RavenLink.FuzzedDatagramsKeepEveryInvariant
             COMMAND ${fuzzer} -runs=300000 -max_len=256 -seed=1)
    set_tests_properties(RavenLink.FuzzedDatagramsKeepEveryInvariant PROPERTIES TIMEOUT 600)
  else()
    message(WARNING "clang++ not found: the ITP packet fuzzer is not built (scripts/setup.sh installs it)")
  endif()
endif()
