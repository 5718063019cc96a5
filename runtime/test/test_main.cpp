// Test entry point: the test components are on the search path before anything loads.
#include <gtest/gtest.h>

#include <cstdlib>

int main(int argc, char** argv) {
  setenv("HUBOT_COMPONENT_PATH", HUBOT_TEST_COMPONENT_DIR, 0);
  setenv("HUBOT_LOG_LEVEL", "warn", 0);
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
