# hubot_add_component(NAME SOURCES...): one component = one plugin library named
# libhubot_component_NAME.so in the build tree's components/ folder, where the runtime
# finds it. Only the registration symbol is exported.
function(hubot_add_component name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  set(target hubot_component_${name})
  add_library(${target} MODULE ${ARG_SOURCES})
  target_link_libraries(${target} PRIVATE hubot::runtime hubot_warnings ${ARG_LIBS})
  set_target_properties(${target} PROPERTIES
    LIBRARY_OUTPUT_DIRECTORY ${HUBOT_COMPONENT_DIR}
    CXX_VISIBILITY_PRESET hidden
    VISIBILITY_INLINES_HIDDEN ON)
  set_property(GLOBAL APPEND PROPERTY HUBOT_COMPONENTS ${target})
endfunction()
