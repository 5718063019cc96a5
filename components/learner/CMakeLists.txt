# The learning phase as a plain C++/Eigen library (no DDS): demonstrations, the synthetic
# generator, segmentation, DTW. The learner component is a thin layer on top.
find_package(Eigen3 3.3 REQUIRED NO_MODULE)

add_library(hubot_learning SHARED
  src/demonstration.cpp
  src/generator.cpp
  src/segmentation.cpp
  src/dtw.cpp
  src/hmm.cpp
  src/gmr.cpp
  src/task_model.cpp
  src/model_file.cpp)
add_library(hubot::learning ALIAS hubot_learning)
target_include_directories(hubot_learning PUBLIC include)
target_link_libraries(hubot_learning PUBLIC Eigen3::Eigen PRIVATE yaml-cpp hubot_core hubot_warnings)

if(HUBOT_BUILD_TESTS)
  foreach(name learning hmm task_model)
    add_executable(${name}_test test/${name}_test.cpp)
    target_link_libraries(${name}_test PRIVATE hubot_learning GTest::gtest_main GTest::gmock hubot_warnings)
    gtest_discover_tests(${name}_test DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
  endforeach()

  # Cross-checks against independent implementations packaged by Debian; the fixture installs them.
  add_test(NAME install_python_references
    COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/test/reference/install.sh)
  set_tests_properties(install_python_references PROPERTIES FIXTURES_SETUP python_references TIMEOUT 900)
  add_executable(hmm_reference_test test/hmm_reference_test.cpp)
  target_link_libraries(hmm_reference_test PRIVATE hubot_learning yaml-cpp GTest::gtest_main hubot_warnings)
  target_include_directories(hmm_reference_test PRIVATE test)
  target_compile_definitions(hmm_reference_test PRIVATE
    HUBOT_POMEGRANATE_SCRIPT="${CMAKE_CURRENT_SOURCE_DIR}/test/reference/pomegranate_em.py"
    HUBOT_SKLEARN_SCRIPT="${CMAKE_CURRENT_SOURCE_DIR}/test/reference/sklearn_gmr.py")
  gtest_discover_tests(hmm_reference_test DISCOVERY_TIMEOUT 60
    PROPERTIES TIMEOUT 300 FIXTURES_REQUIRED python_references)
endif()

# The learner component: a thin adapter on the library.
hubot_add_component(learner SOURCES learner_component.cpp LIBS hubot_learning)

if(HUBOT_BUILD_TESTS)
  add_executable(learner_component_test test/learner_component_test.cpp)
  target_link_libraries(learner_component_test PRIVATE hubot_learning hubot::testing GTest::gtest_main GTest::gmock hubot_warnings)
  add_dependencies(learner_component_test hubot_component_learner)
  gtest_discover_tests(learner_component_test DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
endif()
