# Message types: fastddsgen compiles idl/*.idl at build time; Hubot's own IDL parser
# checks the same files and writes the type registry (name -> self-contained IDL text).
set(HUBOT_IDL_FILES common robot master vision execution foxglove introspection)
set(gen_dir ${CMAKE_CURRENT_BINARY_DIR}/gen)
set(msg_dir ${gen_dir}/hubot/msg)

set(idl_paths "")
set(gen_sources "")
foreach(stem ${HUBOT_IDL_FILES})
  list(APPEND idl_paths ${CMAKE_CURRENT_SOURCE_DIR}/${stem}.idl)
  list(APPEND gen_sources ${msg_dir}/${stem}.cxx ${msg_dir}/${stem}PubSubTypes.cxx)
endforeach()

add_custom_command(
  OUTPUT ${gen_sources}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${msg_dir}
  COMMAND ${FASTDDSGEN} -replace -d ${msg_dir} -I ${CMAKE_CURRENT_SOURCE_DIR} ${idl_paths} > ${gen_dir}/fastddsgen.log
  DEPENDS ${idl_paths}
  COMMENT "fastddsgen: compiling idl/*.idl"
  VERBATIM)

# The IDL parser and the type-driven CDR codec (no DDS).
add_library(hubot_idl SHARED src/idl.cpp src/cdr.cpp src/recorded_types.cpp)
add_library(hubot::idl ALIAS hubot_idl)
target_include_directories(hubot_idl PUBLIC include)
target_link_libraries(hubot_idl PUBLIC yaml-cpp PRIVATE hubot_warnings)

add_executable(hubot_idl_registry_gen tools/idl_registry_gen.cpp)
target_link_libraries(hubot_idl_registry_gen PRIVATE hubot_idl hubot_warnings)

add_custom_command(
  OUTPUT ${gen_dir}/hubot_type_table.cpp ${gen_dir}/hubot/idl/msgs.hpp
  COMMAND hubot_idl_registry_gen ${gen_dir} ${idl_paths}
  DEPENDS ${idl_paths} hubot_idl_registry_gen
  COMMENT "Writing the Hubot type registry"
  VERBATIM)

add_library(hubot_msgs SHARED ${gen_sources} ${gen_dir}/hubot_type_table.cpp src/types.cpp)
add_library(hubot::msgs ALIAS hubot_msgs)
target_include_directories(hubot_msgs PUBLIC ${gen_dir} ${msg_dir} include)
target_link_libraries(hubot_msgs PUBLIC fastcdr fastrtps hubot_idl hubot_core)

if(HUBOT_BUILD_TESTS)
  hubot_test(idl_test LIBS hubot_msgs fastrtps GTest::gtest_main GTest::gmock LABELS unit)
  hubot_test(cdr_test LIBS hubot_msgs fastrtps GTest::gtest_main GTest::gmock LABELS unit)
endif()
