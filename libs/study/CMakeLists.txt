# The user study as a plain C++ library (no DDS): the simulated surgeon's human-factors model,
# its task scripts, the population and protocol, the measures, and the statistics (summaries,
# the paired Wilcoxon signed-rank test, effect sizes, bootstrap intervals). The sim_operator
# component and the study runner (`hubot study`) go on top.
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
add_library(hubot_study SHARED src/statistics.cpp src/operator.cpp src/measures.cpp src/population.cpp src/scripts.cpp)
add_library(hubot::study ALIAS hubot_study)
target_include_directories(hubot_study PUBLIC include)
# The scripts work over the places the demonstrations are generated on (the learning library).
target_link_libraries(hubot_study PUBLIC Eigen3::Eigen PRIVATE hubot_learning hubot_warnings)

if(HUBOT_BUILD_TESTS)
  # Checked against Debian's SciPy, installed by the learning library's reference fixture.
  hubot_test(statistics_test LIBS hubot_study GTest::gtest_main FIXTURES python_references LABELS unit
             DEFINES HUBOT_SCIPY_SCRIPT="${CMAKE_CURRENT_SOURCE_DIR}/test/reference/scipy_stats.py")
  hubot_test(operator_test LIBS hubot_study GTest::gtest_main LABELS unit)
endif()
