// sim_touch: the simulated Geomagic Touch pair (hubot/haptics/sim_touch.hpp) as a haptic device
// driver, its parameters declared in hubot_driver_spec.
#include "hubot/haptic_renderer/driver.hpp"
#include "hubot/haptics/sim_touch.hpp"

namespace {

hubot::haptics::HapticDevice* make(const hubot::ParamMap& p) {
  hubot::haptics::SimTouch::Options o;
  o.hand_stiffness = std::get<double>(p.at("hand_stiffness"));
  o.lag_s = std::get<double>(p.at("lag"));
  o.max_force_n = std::get<double>(p.at("max_force"));
  const auto& w = std::get<std::vector<double>>(p.at("workspace"));
  o.half_extent = Eigen::Vector3d(w.at(0), w.at(1), w.at(2));
  return new hubot::haptics::SimTouch(o);
}

hubot::ComponentSpec driver_spec() {
  return hubot::ComponentSpec("sim_touch",
                              "two simulated Geomagic Touch masters, each held by a simulated hand "
                              "(topic sim/hands)")
      .param_double("hand_stiffness", 150.0, "N/m", {10, 5000},
                    "the hand's grip: 2 N moves a stylus held at 150 N/m by 13 mm")
      .param_double("lag", 0.01, "s", {1e-4, 1}, "how long the stylus takes to follow the hand")
      .param_double("max_force", 3.3, "N", {0, 10},
                    "the device's peak force: larger ones are saturated")
      .param_doubles("workspace", {0.08, 0.06, 0.035}, "m", {1e-3, 1},
                     "half-extents x, y, z of the stylus's box around the device origin", 3);
}

}  // namespace

HUBOT_REGISTER_HAPTIC_DEVICE(make, driver_spec)
