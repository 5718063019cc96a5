# Build helpers: one way to add a component, a test or a fixture.

# hubot_add_component(NAME SOURCES... [LIBS...]): one component = one plugin library named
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

# hubot_add_component_variants(SOURCE file DEFINE MACRO DIR folder VARIANTS n:name... [OUT var]):
# one source built as several plugins, each with MACRO=n, into a folder of their own
# (components for tests and benchmarks, kept off the normal search path).
function(hubot_add_component_variants)
  cmake_parse_arguments(ARG "" "SOURCE;DEFINE;DIR;OUT" "VARIANTS" ${ARGN})
  set(targets "")
  foreach(entry ${ARG_VARIANTS})
    string(REPLACE ":" ";" parts ${entry})
    list(GET parts 0 n)
    list(GET parts 1 name)
    add_library(hubot_component_${name} MODULE ${ARG_SOURCE})
    target_compile_definitions(hubot_component_${name} PRIVATE ${ARG_DEFINE}=${n})
    target_link_libraries(hubot_component_${name} PRIVATE hubot::runtime hubot_warnings spdlog::spdlog)
    set_target_properties(hubot_component_${name} PROPERTIES
      LIBRARY_OUTPUT_DIRECTORY ${ARG_DIR} CXX_VISIBILITY_PRESET hidden)
    list(APPEND targets hubot_component_${name})
  endforeach()
  if(ARG_OUT)
    set(${ARG_OUT} ${targets} PARENT_SCOPE)
  endif()
endfunction()

# hubot_test(NAME [SOURCES...] [LIBS...] [DEPENDS targets...] [FIXTURES fixture...]
#            [DEFINES...] [LABELS...] [REAL_TIME] [COUNTS_ALLOCATIONS]):
# a GoogleTest executable (default source: test/NAME.cpp) whose cases CTest discovers one at a
# time. DEPENDS are targets it needs built (components it loads); FIXTURES the CTest fixtures its
# cases need (installed packages); LABELS select it for the sanitizer runs (see scripts/test.sh).
# REAL_TIME: its cases run a loop or a whole rig in real time and check its timing or rate:
# CTest runs them one at a time (the realtime_rig lock) with nothing beside them on the two cores
# (PROCESSORS 2), so a loaded machine does not fail them for its own sake.
# COUNTS_ALLOCATIONS: the test replaces operator new with malloc, which GCC's
# mismatched-new-delete check cannot follow.
function(hubot_test name)
  cmake_parse_arguments(ARG "COUNTS_ALLOCATIONS;REAL_TIME" "" "SOURCES;LIBS;DEPENDS;FIXTURES;DEFINES;LABELS" ${ARGN})
  if(NOT ARG_SOURCES)
    set(ARG_SOURCES test/${name}.cpp)
  endif()
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE hubot_warnings hubot_testing_scratch ${ARG_LIBS})
  if(ARG_DEFINES)
    target_compile_definitions(${name} PRIVATE ${ARG_DEFINES})
  endif()
  if(ARG_DEPENDS)
    add_dependencies(${name} ${ARG_DEPENDS})
  endif()
  if(ARG_COUNTS_ALLOCATIONS)
    target_compile_options(${name} PRIVATE -Wno-mismatched-new-delete)
  endif()
  # A test skipped (GTEST_SKIP, with its reason) shows as skipped, never as passed.
  set(props TIMEOUT 300 SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]")
  if(ARG_FIXTURES)
    list(APPEND props FIXTURES_REQUIRED "${ARG_FIXTURES}")
  endif()
  if(ARG_LABELS)
    list(APPEND props LABELS "${ARG_LABELS}")
  endif()
  if(ARG_REAL_TIME)
    list(APPEND props RESOURCE_LOCK realtime_rig PROCESSORS 2)
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES ${props})
endfunction()
