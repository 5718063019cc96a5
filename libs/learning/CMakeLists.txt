# The learning phase as a plain C++/Eigen library (no DDS): demonstrations, the synthetic
# generator, segmentation, DTW, continuous HMMs, GMR, the task model and its file.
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
target_link_libraries(hubot_learning PUBLIC Eigen3::Eigen hubot_core PRIVATE yaml-cpp hubot_warnings)

if(HUBOT_BUILD_TESTS)
  foreach(name learning hmm task_model)
    hubot_test(${name}_test LIBS hubot_learning GTest::gtest_main GTest::gmock LABELS unit)
  endforeach()

  # Cross-checks against independent implementations packaged by Debian; the fixture installs them.
  add_test(NAME install_python_references
    COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/test/reference/install.sh)
  set_tests_properties(install_python_references PROPERTIES FIXTURES_SETUP python_references TIMEOUT 900)
  hubot_test(hmm_reference_test LIBS hubot_learning yaml-cpp GTest::gtest_main FIXTURES python_references
    DEFINES HUBOT_POMEGRANATE_SCRIPT="${CMAKE_CURRENT_SOURCE_DIR}/test/reference/pomegranate_em.py"
            HUBOT_SKLEARN_SCRIPT="${CMAKE_CURRENT_SOURCE_DIR}/test/reference/sklearn_gmr.py")
  target_include_directories(hmm_reference_test PRIVATE test)
endif()
