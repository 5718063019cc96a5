# The haptic renderer and its device drivers. A driver is a MODULE library
# libhubot_haptic_<name>.so next to the components (the ABI: include/hubot/haptic_renderer/driver.hpp; the devices: libs/haptics).
find_package(Eigen3 3.3 REQUIRED NO_MODULE)

hubot_add_component(haptic_renderer SOURCES haptic_renderer_component.cpp device_loader.cpp LIBS hubot_execution hubot_haptics)
target_include_directories(hubot_component_haptic_renderer PRIVATE include)

# A haptic driver: a MODULE library libhubot_haptic_<name>.so in `dir`.
function(hubot_haptic_driver target name dir)
  cmake_parse_arguments(D "" "" "SOURCES;LIBS;INCLUDES" ${ARGN})
  add_library(${target} MODULE ${D_SOURCES})
  target_include_directories(${target} PRIVATE include ${D_INCLUDES})
  target_link_libraries(${target} PRIVATE hubot::runtime hubot_haptics hubot_warnings ${D_LIBS})
  set_target_properties(${target} PROPERTIES
    OUTPUT_NAME hubot_haptic_${name} LIBRARY_OUTPUT_DIRECTORY ${dir}
    CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
endfunction()

hubot_haptic_driver(hubot_haptic_sim_touch sim_touch ${HUBOT_COMPONENT_DIR} SOURCES sim_touch_driver.cpp)
add_dependencies(hubot_component_haptic_renderer hubot_haptic_sim_touch)

# The Geomagic Touch driver, against the vendor's OpenHaptics SDK (not in Debian): on the rig,
# cmake -DHUBOT_WITH_OPENHAPTICS=ON (-DOPENHAPTICS_ROOT=/opt/OpenHaptics if it is elsewhere).
option(HUBOT_WITH_OPENHAPTICS "build the Geomagic Touch driver against the OpenHaptics SDK" OFF)
if(HUBOT_WITH_OPENHAPTICS)
  find_path(OPENHAPTICS_INCLUDE_DIR HD/hd.h HINTS ${OPENHAPTICS_ROOT}/include /opt/OpenHaptics/Developer/include)
  find_library(OPENHAPTICS_HD_LIBRARY HD HINTS ${OPENHAPTICS_ROOT}/lib /opt/OpenHaptics/Developer/lib)
  if(NOT OPENHAPTICS_INCLUDE_DIR OR NOT OPENHAPTICS_HD_LIBRARY)
    message(FATAL_ERROR "HUBOT_WITH_OPENHAPTICS: the OpenHaptics SDK is not found (HD/hd.h: ${OPENHAPTICS_INCLUDE_DIR}, "
                        "libHD: ${OPENHAPTICS_HD_LIBRARY}); install it, or give -DOPENHAPTICS_ROOT=DIR")
  endif()
  hubot_haptic_driver(hubot_haptic_openhaptics openhaptics ${HUBOT_COMPONENT_DIR} SOURCES openhaptics/touch_driver.cpp
                      INCLUDES ${OPENHAPTICS_INCLUDE_DIR} LIBS ${OPENHAPTICS_HD_LIBRARY})
endif()

if(HUBOT_BUILD_TESTS)
  # TEST ONLY: the same Touch driver against a stand-in for the HD library (test/hd_shim), in a
  # folder of its own that no graph searches unless a test says so.
  set(HUBOT_TEST_DRIVER_DIR ${CMAKE_BINARY_DIR}/test_drivers)
  add_library(hubot_hd_shim SHARED test/hd_shim/hd_shim.cpp)
  target_include_directories(hubot_hd_shim PUBLIC test/hd_shim)
  target_link_libraries(hubot_hd_shim PRIVATE hubot_warnings Threads::Threads)
  set_target_properties(hubot_hd_shim PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${HUBOT_TEST_DRIVER_DIR})
  hubot_haptic_driver(hubot_haptic_openhaptics_shim openhaptics ${HUBOT_TEST_DRIVER_DIR} SOURCES openhaptics/touch_driver.cpp
                      LIBS hubot_hd_shim)

  hubot_test(haptic_renderer_component_test LIBS hubot::testing GTest::gtest_main GTest::gmock Eigen3::Eigen hubot_hd_shim
             DEFINES HUBOT_TEST_DRIVER_DIR="${HUBOT_TEST_DRIVER_DIR}"
             DEPENDS hubot_component_haptic_renderer hubot_haptic_sim_touch hubot_haptic_openhaptics_shim LABELS realtime)
  hubot_test(haptic_renderer_allocation_test LIBS hubot::testing hubot::testing_allocations GTest::gtest_main
             DEPENDS hubot_component_haptic_renderer hubot_haptic_sim_touch LABELS allocations
             REAL_TIME)
  hubot_test(haptic_renderer_sim_touch_test SOURCES test/haptic_renderer_sim_touch_test.cpp device_loader.cpp
             LIBS hubot::runtime hubot_haptics GTest::gtest_main GTest::gmock
             DEFINES HUBOT_DRIVER_DIR="${HUBOT_COMPONENT_DIR}" DEPENDS hubot_haptic_sim_touch LABELS unit)
  target_include_directories(haptic_renderer_sim_touch_test PRIVATE include)
  hubot_test(haptic_renderer_openhaptics_test SOURCES test/haptic_renderer_openhaptics_test.cpp device_loader.cpp
             LIBS hubot::runtime hubot_haptics hubot_hd_shim GTest::gtest_main GTest::gmock
             DEFINES HUBOT_TEST_DRIVER_DIR="${HUBOT_TEST_DRIVER_DIR}" DEPENDS hubot_haptic_openhaptics_shim LABELS threads)
  target_include_directories(haptic_renderer_openhaptics_test PRIVATE include)
endif()
