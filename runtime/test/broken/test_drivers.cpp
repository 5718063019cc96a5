// Drivers of a test kind ("testkind"), for the plugin catalog's driver loading: a good one, one
// whose declared name is not its file's, and a library that declares nothing.
#include <hubot/runtime/catalog.hpp>

#if DRIVER_KIND == 1 || DRIVER_KIND == 2
extern "C" __attribute__((visibility("default"))) void hubot_driver_spec(
    hubot::ComponentSpec* spec) {
  // Built as libhubot_testkind_good.so (1) and as libhubot_testkind_other.so (2).
  *spec = hubot::ComponentSpec("good", "a test driver")
              .param_double("gain", 1.0, "", {0.0, 10.0}, "how much");
}
#else
extern "C" __attribute__((visibility("default"))) int not_a_driver() { return 7; }
#endif
