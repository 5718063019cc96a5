// Plugins that are broken on purpose, for the loader's error messages.
#include <hubot/idl/msgs.hpp>
#include <hubot/runtime/component.hpp>

#if BROKEN_KIND == 1
// A shared library without the registration symbol.
extern "C" int not_a_component() { return 42; }

#elif BROKEN_KIND == 2
// Registers a type whose name does not match the file name.
class Misnamed : public hubot::Component {
 public:
  static hubot::ComponentSpec spec() { return hubot::ComponentSpec("some_other_name", "misnamed"); }
  explicit Misnamed(hubot::Context&) {}
};
HUBOT_REGISTER_COMPONENT(Misnamed)

#elif BROKEN_KIND == 3
// Built for another component ABI.
HUBOT_COMPONENT_EXPORT const hubot::ComponentFactory* hubot_component_factory() {
  static const hubot::ComponentFactory f{hubot::kComponentAbiVersion + 41, nullptr, nullptr};
  return &f;
}
#endif

#if BROKEN_KIND == 4
// Needs a symbol no library provides: dlopen fails.
void a_function_nobody_defines();
extern "C" int use_it() {
  a_function_nobody_defines();
  return 0;
}
#endif
