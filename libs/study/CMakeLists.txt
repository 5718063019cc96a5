# The user study's statistics as a plain C++ library (no DDS): summaries, the paired Wilcoxon
# signed-rank test, effect sizes, bootstrap intervals. The study runner goes on top.
add_library(hubot_study SHARED src/statistics.cpp)
add_library(hubot::study ALIAS hubot_study)
target_include_directories(hubot_study PUBLIC include)
target_link_libraries(hubot_study PRIVATE hubot_warnings)

if(HUBOT_BUILD_TESTS)
  # Checked against Debian's SciPy, installed by the learning library's reference fixture.
  hubot_test(statistics_test LIBS hubot_study GTest::gtest_main FIXTURES python_references LABELS unit
             DEFINES HUBOT_SCIPY_SCRIPT="${CMAKE_CURRENT_SOURCE_DIR}/test/reference/scipy_stats.py")
endif()
