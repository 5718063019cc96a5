// scene: the trial in 3-D for Foxglove's and Lichtblick's panels, in their well-known schemas
// (idl/foxglove.idl), live through the view and in every recording. The frames (robot, tools,
// camera, masters, styluses) as FrameTransforms; the tools, each arm's current path point and
// its forbidden region (the force law's own shape: sphere or GMR ellipsoid), the force on each
// master, the landmarks and the mode as a SceneUpdate; the guiding path as a SceneUpdate of its
// own (sent again each second, so a late viewer or a seek in a recording finds it); the
// endoscope's left image and the overlay as CompressedImages. A thin adapter: the region's shape
// is the execution library's, the image codec the vision library's.
#include <spdlog/spdlog.h>

#include <cmath>
#include <hubot/core/pose.hpp>
#include <hubot/core/rig_file.hpp>
#include <hubot/idl/msg_eigen.hpp>
#include <hubot/idl/msgs.hpp>
#include <hubot/idl/topics.hpp>
#include <hubot/runtime/component.hpp>
#include <opencv2/core.hpp>

#include "hubot/execution/guidance.hpp"
#include "hubot/execution/teleop.hpp"
#include "hubot/execution/teleop_parameters.hpp"
#include "hubot/vision/calibration.hpp"
#include "hubot/vision/image_codec.hpp"

namespace hubot::components {

namespace fg = ::foxglove;

namespace {

constexpr const char* kArm[2] = {"left", "right"};

/// A time of the graph clock as Foxglove's schemas carry it.
fg::Time foxglove_time(std::int64_t ns) {
  const msg::Time m = to_time(ns);
  fg::Time t;
  t.sec(m.sec());
  t.nsec(m.nsec());
  return t;
}

fg::base::Color rgba(double r, double g, double b, double a) {
  fg::base::Color c;
  c.r(r);
  c.g(g);
  c.b(b);
  c.a(a);
  return c;
}

// The arms' colours, as the Raven names them: gold (left) and green (right).
const fg::base::Color kArmColor[2] = {rgba(0.85, 0.65, 0.13, 1), rgba(0.2, 0.7, 0.3, 1)};

fg::base::Pose pose(const Eigen::Vector3d& p,
                    const Eigen::Quaterniond& q = Eigen::Quaterniond::Identity()) {
  fg::base::Pose out;
  out.position().x(p.x());
  out.position().y(p.y());
  out.position().z(p.z());
  out.orientation().x(q.x());
  out.orientation().y(q.y());
  out.orientation().z(q.z());
  out.orientation().w(q.w());
  return out;
}

fg::Vector3 vec(const Eigen::Vector3d& v) {
  fg::Vector3 out;
  out.x(v.x());
  out.y(v.y());
  out.z(v.z());
  return out;
}

fg::FrameTransform transform(std::uint64_t stamp, const std::string& parent,
                             const std::string& child, const Eigen::Vector3d& p,
                             const Eigen::Quaterniond& q) {
  fg::FrameTransform t;
  t.timestamp(foxglove_time(stamp));
  t.parent_frame_id(parent);
  t.child_frame_id(child);
  t.translation(vec(p));
  const Eigen::Quaterniond n = q.normalized();
  t.rotation().x(n.x());
  t.rotation().y(n.y());
  t.rotation().z(n.z());
  t.rotation().w(n.w());
  return t;
}

fg::SceneEntity entity(std::uint64_t stamp, const std::string& frame, const std::string& id,
                       bool frame_locked) {
  fg::SceneEntity e;
  e.timestamp(foxglove_time(stamp));
  e.frame_id(frame);
  e.id(id);
  e.frame_locked(frame_locked);
  return e;
}

fg::SpherePrimitive sphere(const Eigen::Vector3d& centre, const Eigen::Quaterniond& q,
                           const Eigen::Vector3d& diameters, const fg::base::Color& c) {
  fg::SpherePrimitive s;
  s.pose(pose(centre, q));
  s.size(vec(diameters));
  s.color(c);
  return s;
}

fg::TextPrimitive text(const Eigen::Vector3d& at, const std::string& what, const fg::base::Color& c,
                       double size) {
  fg::TextPrimitive t;
  t.pose(pose(at));
  t.billboard(true);
  t.font_size(size);
  t.scale_invariant(true);
  t.color(c);
  t.text(what);
  return t;
}

bool finite(const Eigen::Vector3d& v) { return v.allFinite(); }
bool finite(const Eigen::Quaterniond& q) { return q.coeffs().allFinite() && q.norm() > 1e-9; }

/// The arbiter's mode as the surgeon reads it (hubot/core/mode.hpp).
const char* mode_label(msg::CollaborationMode m) {
  const auto mode = from_msg(m);
  return mode ? hubot::mode_label(*mode) : "?";
}

}  // namespace

class Scene : public Component {
 public:
  static ComponentSpec spec() {
    return ComponentSpec("scene",
                         "The trial in 3-D for Foxglove and Lichtblick: frames, tools, path, "
                         "regions, forces, images")
        .optional_input(topics::robot_measured_cp, "sensor", "where the tools are")
        .optional_input(topics::masters_measured_cp, "sensor", "where the styluses are")
        .optional_input(topics::masters_servo_cf, "command", "the force on each master")
        .optional_input(topics::arbiter_state, "sensor",
                        "the mode and each arm's current path point")
        .optional_input(topics::learner_guiding_path, "latched", "the guiding path")
        .optional_input(topics::vision_landmarks, "sensor", "the tools' and sites' markers")
        .optional_input(topics::camera_stereo, "sensor",
                        "the endoscope's images (the left one is shown)")
        .optional_input(topics::vision_overlay, "sensor", "the overlay")
        .output(topics::scene_transforms, "default",
                "the frames: robot, tools, camera, masters, styluses")
        .output(topics::scene_entities, "default",
                "tools, current path points, regions, forces, landmarks, mode")
        .output(topics::scene_path, "latched", "the guiding path of each arm")
        .output(topics::scene_camera, "sensor", "the endoscope's left image (JPEG)")
        .output(topics::scene_overlay, "sensor", "the overlay (JPEG)")
        .rate(topics::scene_transforms,
              [](const ParamMap& p) {
                return PortRate{std::get<double>(p.at("rate")), {}, 0};
              })
        .rate(topics::scene_entities,
              [](const ParamMap& p) {
                return PortRate{std::get<double>(p.at("rate")), {}, 0};
              })
        .param_double("rate", 30.0, "Hz", {1.0, 200.0},
                      "how often the frames and the entities are sent")
        .param_double("path_period", 1.0, "s", {0.1, 60.0},
                      "how often the guiding path is sent again")
        .param_double("image_rate", 10.0, "Hz", {0.1, 60.0}, "the camera image at most this often")
        .param_int("jpeg_quality", 80, "", {1, 100}, "JPEG quality of a raw camera image")
        .param_string("hand_eye", "", "the hand-eye file (empty: the camera frame is not placed)")
        .param_doubles("left_master_at", {-0.25, 0.15, -0.10}, "m", {-10.0, 10.0},
                       "where the left master's touch frame is drawn, task frame", 3)
        .param_doubles("right_master_at", {-0.25, -0.15, -0.10}, "m", {-10.0, 10.0},
                       "where the right master's touch frame is drawn, task frame", 3)
        .param_double("force_scale", 0.02, "m/N", {1e-4, 1.0}, "length of a force arrow per newton")
        .param_double("console_timeout", 0.25, "s", {0.01, 10.0},
                      "no arbiter state for this long: no mode is shown (NO ARBITER)")
        .declare(execution::teleoperation_parameters<ComponentSpec>)
        .rig()
        // The forbidden region as the haptic renderer shapes it (give both the same values).
        .param_double("radius", 0.005, "m", {1e-4, 0.1}, "S_rd: the region's radius")
        .param_bool("ellipsoid", false, "regions shaped by the path covariance")
        .param_double("sigmas", 2.0, "", {0.5, 10.0}, "ellipsoid half-axes in standard deviations")
        .run_on_own_thread();
  }

  explicit Scene(Context& ctx)
      : ctx_(ctx),
        transforms_out_(ctx.publisher(topics::scene_transforms)),
        entities_out_(ctx.publisher(topics::scene_entities)),
        path_out_(ctx.publisher(topics::scene_path)),
        camera_out_(ctx.publisher(topics::scene_camera)),
        overlay_out_(ctx.publisher(topics::scene_overlay)),
        image_period_ns_(static_cast<std::int64_t>(1e9 / ctx.param<double>("image_rate"))),
        jpeg_quality_(static_cast<int>(ctx.param<std::int64_t>("jpeg_quality"))),
        force_scale_(ctx.param<double>("force_scale")) {
    law_.radius_m = ctx.param<double>("radius");
    law_.ellipsoid = ctx.param<bool>("ellipsoid");
    law_.sigmas = ctx.param<double>("sigmas");
    const char* at[2] = {"left_master_at", "right_master_at"};
    const char* itp[2] = {"left_itp_to_robot", "right_itp_to_robot"};
    for (std::size_t a = 0; a < 2; ++a) {
      const auto v = ctx.param<std::vector<double>>(at[a]);
      master_at_[a] = Eigen::Vector3d(v[0], v[1], v[2]);
      // Drawn turned as teleoperation maps it, so a stylus and its tool move alike on screen.
      const Eigen::Matrix3d r =
          execution::rotation_from_row_major(ctx.param<std::vector<double>>(itp[a]), itp[a]) *
          execution::touch_to_itp();
      master_turn_[a] = Eigen::Quaterniond(r);
    }
    if (const auto file = ctx.param<std::string>("hand_eye"); !file.empty()) {
      camera_ = vision::camera_to_task(vision::load_hand_eye(file), rig_, file);
      have_camera_ = true;
    }

    ctx.subscribe(topics::robot_measured_cp, [this](const msg::RobotState& s) {
      robot_ = s;
      have_robot_ = true;
    });
    ctx.subscribe(topics::masters_measured_cp, [this](const msg::MasterState& s) {
      masters_ = s;
      have_masters_ = true;
    });
    ctx.subscribe(topics::masters_servo_cf, [this](const msg::HapticForce& f) {
      force_ = f;
      have_force_ = true;
    });
    ctx.subscribe(topics::arbiter_state, [this](const msg::ArbiterState& s) {
      arbiter_ = s;
      have_arbiter_ = true;
      arbiter_heard_ns_ = steady_ns();
    });
    console_timeout_ns_ = static_cast<std::int64_t>(ctx.param<double>("console_timeout") * 1e9);
    ctx.subscribe(topics::vision_landmarks, [this](const msg::Landmarks& l) {
      landmarks_ = l;
      have_landmarks_ = true;
    });
    ctx.subscribe(topics::learner_guiding_path, [this](const msg::GuidingPath& g) { on_path(g); });
    ctx.subscribe(topics::camera_stereo, [this](const msg::StereoImage& s) { on_camera(s); });
    ctx.subscribe(topics::vision_overlay, [this](const msg::CompressedImage& o) { on_overlay(o); });
    ctx.timer(
        std::chrono::nanoseconds(static_cast<std::int64_t>(1e9 / ctx.param<double>("rate"))),
        [this] { send(); }, "scene");
    ctx.timer(
        std::chrono::nanoseconds(static_cast<std::int64_t>(ctx.param<double>("path_period") * 1e9)),
        [this] {
          if (have_path_) send_path();
        },
        "path");
  }

  void on_stop() override {
    ctx_.log().info("scene: {} updates, {} path updates, {} camera and {} overlay images", updates_,
                    path_updates_, camera_images_, overlay_images_);
  }

 private:
  std::uint64_t now_ns() const { return static_cast<std::uint64_t>(ctx_.now().count()); }

  void send() {
    const std::uint64_t stamp = now_ns();
    send_transforms(stamp);
    send_entities(stamp);
    ++updates_;
  }

  void send_transforms(std::uint64_t stamp) {
    fg::FrameTransforms out;
    auto& t = out.transforms();
    const std::string base(kTaskFrame);
    if (have_robot_ && robot_.valid()) {
      const auto tools = tools_of(robot_);
      for (std::size_t a = 0; a < 2; ++a)
        if (finite(tools[a]))
          t.push_back(transform(stamp, base, std::string("tool_") + kArm[a], tools[a].position,
                                tools[a].orientation));
    }
    if (have_camera_)
      t.push_back(transform(stamp, base, vision::kCameraFrame, camera_.translation(),
                            Eigen::Quaterniond(camera_.rotation())));
    // Each arm's base frame, where the rig file puts it.
    for (const ArmLimits& arm : rig_.arms)
      t.push_back(transform(stamp, base, arm.frame, arm.base.translation(),
                            Eigen::Quaterniond(arm.base.linear())));
    for (std::size_t a = 0; a < 2; ++a) {
      const std::string touch = std::string("touch_") + kArm[a];
      t.push_back(transform(stamp, base, touch, master_at_[a], master_turn_[a]));
      if (have_masters_ && masters_.valid()) {
        const Eigen::Vector3d p = from_msg(masters_.masters()[a].stylus().position());
        const Eigen::Quaterniond q = from_msg(masters_.masters()[a].stylus().orientation());
        if (finite(p) && finite(q))
          t.push_back(transform(stamp, touch, std::string("stylus_") + kArm[a], p, q));
      }
    }
    transforms_out_.publish(out);
  }

  void send_entities(std::uint64_t stamp) {
    fg::SceneUpdate out;
    auto& e = out.entities();
    const std::string base(kTaskFrame);
    for (std::size_t a = 0; a < 2; ++a) {
      e.push_back(tool(stamp, a));
      e.push_back(target(stamp, a));
      e.push_back(force(stamp, a));
    }
    e.push_back(landmarks(stamp));
    fg::SceneEntity mode = entity(stamp, base, "mode", false);
    if (arbiter_alive()) {
      std::string what = mode_label(arbiter_.mode());
      if (!arbiter_.reason().empty()) what += ": " + arbiter_.reason();
      mode.texts().push_back(text(Eigen::Vector3d(0.05, 0, -0.02), what, mode_color(1.0), 14));
      if (!arbiter_.alarm().empty())
        mode.texts().push_back(
            text(Eigen::Vector3d(0.05, 0, -0.035), arbiter_.alarm(), rgba(0.9, 0.1, 0.1, 1.0), 14));
    } else if (have_arbiter_) {
      // Never the last mode of an arbiter that is gone.
      mode.texts().push_back(text(Eigen::Vector3d(0.05, 0, -0.02),
                                  std::string(kNoArbiterLabel) + ": its state stopped",
                                  mode_color(1.0), 14));
    }
    e.push_back(std::move(mode));
    entities_out_.publish(out);
  }

  /// The mode's colour, as the overlay's (hubot/core/mode.hpp); none: no arbiter.
  static fg::base::Color colour(std::optional<Mode> mode, double alpha) {
    const Rgb c = mode ? mode_colour(*mode) : kNoArbiterColour;
    return rgba(c.r / 255.0, c.g / 255.0, c.b / 255.0, alpha);
  }
  /// The arbiter's mode's colour now.
  fg::base::Color mode_color(double alpha) const {
    return colour(arbiter_alive() ? from_msg(arbiter_.mode()) : std::nullopt, alpha);
  }

  /// The instrument, drawn in its tool frame: a shaft along +z behind the tip and two jaws
  /// opened by the grasp angle about y.
  fg::SceneEntity tool(std::uint64_t stamp, std::size_t a) const {
    fg::SceneEntity e =
        entity(stamp, std::string("tool_") + kArm[a], std::string("tool/") + kArm[a], true);
    if (!have_robot_ || !robot_.valid()) return e;  // no tool frame: nothing drawn
    fg::CylinderPrimitive shaft;
    shaft.pose(pose(Eigen::Vector3d(0, 0, 0.04)));
    shaft.size(vec(Eigen::Vector3d(0.005, 0.005, 0.06)));
    shaft.bottom_scale(1);
    shaft.top_scale(1);
    shaft.color(kArmColor[a]);
    e.cylinders().push_back(shaft);
    const double half = 0.5 * std::clamp(robot_.arms()[a].grasp(), 0.0, 1.6);
    for (const double side : {1.0, -1.0}) {
      const Eigen::Quaterniond q(Eigen::AngleAxisd(side * half, Eigen::Vector3d::UnitY()));
      fg::CubePrimitive jaw;
      jaw.pose(pose(q * Eigen::Vector3d(0, 0, 0.005), q));
      jaw.size(vec(Eigen::Vector3d(0.0015, 0.003, 0.01)));
      jaw.color(kArmColor[a]);
      e.cubes().push_back(jaw);
    }
    return e;
  }

  /// The arm's current path point and its forbidden region, in the task frame, coloured by mode.
  fg::SceneEntity target(std::uint64_t stamp, std::size_t a) const {
    fg::SceneEntity e =
        entity(stamp, std::string(kTaskFrame), std::string("region/") + kArm[a], false);
    if (!arbiter_alive() || !have_path_ || paths_[a].empty()) return e;
    const auto& arm = arbiter_.arms()[a];
    const Eigen::Vector3d p = from_msg(arm.target());
    if (!finite(p)) return e;
    const std::size_t i = std::min<std::size_t>(arm.path_index(), paths_[a].size() - 1);
    const execution::RegionShape shape = execution::region_shape(law_, paths_[a][i].covariance);
    e.spheres().push_back(sphere(p, Eigen::Quaterniond::Identity(),
                                 Eigen::Vector3d::Constant(0.003), mode_color(1.0)));
    e.spheres().push_back(
        sphere(p, Eigen::Quaterniond(shape.axes), 2.0 * shape.half_axes, mode_color(0.25)));
    fg::KeyValuePair index;
    index.key("path_index");
    index.value(std::to_string(arm.path_index()));
    e.metadata().push_back(index);
    return e;
  }

  /// The force rendered on the master, at its stylus, in the touch frame.
  fg::SceneEntity force(std::uint64_t stamp, std::size_t a) const {
    fg::SceneEntity e =
        entity(stamp, std::string("touch_") + kArm[a], std::string("force/") + kArm[a], false);
    if (!have_force_ || !have_masters_ || !masters_.valid()) return e;
    const Eigen::Vector3d f = from_msg(force_.force()[a]);
    const Eigen::Vector3d at = from_msg(masters_.masters()[a].stylus().position());
    const double n = f.norm();
    if (!finite(f) || !finite(at) || n < 1e-3) return e;
    fg::ArrowPrimitive arrow;
    arrow.pose(pose(at, Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitX(), f)));
    const double length = n * force_scale_;
    arrow.shaft_length(0.75 * length);
    arrow.shaft_diameter(0.002);
    arrow.head_length(0.25 * length);
    arrow.head_diameter(0.005);
    arrow.color(rgba(0.9, 0.1, 0.1, 1));
    e.arrows().push_back(arrow);
    fg::KeyValuePair newtons;
    newtons.key("force_N");
    newtons.value(std::to_string(n));
    e.metadata().push_back(newtons);
    return e;
  }

  /// The markers vision sees, in their frame (robot, or the camera's before hand-eye).
  fg::SceneEntity landmarks(std::uint64_t stamp) const {
    const std::string frame = have_landmarks_ && !landmarks_.header().frame_id().empty()
                                  ? landmarks_.header().frame_id()
                                  : std::string(kTaskFrame);
    fg::SceneEntity e = entity(stamp, frame, "landmarks", false);
    if (!have_landmarks_) return e;
    const char* names[4] = {"left tool", "right tool", "site 2", "site 3"};
    const fg::base::Color colors[4] = {kArmColor[0], kArmColor[1], rgba(0.9, 0.15, 0.15, 1),
                                       rgba(0.15, 0.3, 0.95, 1)};
    for (const auto& l : landmarks_.items()) {
      const Eigen::Vector3d p = from_msg(l.position());
      if (!(l.confidence() > 0) || !finite(p)) continue;
      const std::size_t k = std::min<std::size_t>(l.id(), 3);
      e.spheres().push_back(
          sphere(p, Eigen::Quaterniond::Identity(), Eigen::Vector3d::Constant(0.004), colors[k]));
      if (l.id() >= 2)
        e.texts().push_back(text(p + Eigen::Vector3d(0, 0, -0.006), names[k], colors[k], 12));
    }
    return e;
  }

  void on_path(const msg::GuidingPath& g) {
    paths_ = paths_of(g);
    path_stamp_ = stamp_ns(g.header());
    have_path_ = true;
    send_path();
  }

  /// Each arm's path as a line, blue where the surgeon works (MANUAL), orange where the robot
  /// moves itself (AUTOMATED).
  void send_path() {
    fg::SceneUpdate out;
    for (std::size_t a = 0; a < 2; ++a) {
      fg::SceneEntity e =
          entity(path_stamp_, std::string(kTaskFrame), std::string("path/") + kArm[a], false);
      fg::LinePrimitive line;
      line.type(fg::LINE_STRIP);
      line.pose(pose(Eigen::Vector3d::Zero()));
      line.thickness(2);
      line.scale_invariant(true);
      line.color(kArmColor[a]);
      for (const auto& p : paths_[a]) {
        if (!finite(p.position)) continue;
        fg::Point3 q;
        q.x(p.position.x());
        q.y(p.position.y());
        q.z(p.position.z());
        line.points().push_back(q);
        line.colors().push_back(
            colour(p.automated ? Mode::kAutomated : Mode::kHapticGuidance, 1.0));
      }
      fg::KeyValuePair n;
      n.key("points");
      n.value(std::to_string(line.points().size()));
      e.metadata().push_back(n);
      if (!line.points().empty()) e.lines().push_back(std::move(line));
      out.entities().push_back(std::move(e));
    }
    path_out_.publish(out);
    ++path_updates_;
  }

  void on_camera(const msg::StereoImage& s) {
    const auto stamp = stamp_ns(s.header());
    if (last_camera_ns_ >= 0 && stamp - last_camera_ns_ < image_period_ns_) return;
    const auto& left = s.left();
    camera_msg_.timestamp(foxglove_time(stamp_ns(s.header())));
    camera_msg_.frame_id(vision::kCameraFrame);
    camera_msg_.format("jpeg");
    try {
      if (left.encoding() == "jpeg") {
        camera_msg_.data().assign(left.data().begin(), left.data().end());
      } else {
        vision::from_image_msg(left, "camera/stereo left", image_);
        vision::encode_jpeg(image_, jpeg_quality_, camera_msg_.data());
      }
    } catch (const std::exception& e) {
      if (++bad_images_ == 1 || bad_images_ % 100 == 0)
        ctx_.log().warn("camera image not shown: {} ({} so far)", e.what(), bad_images_);
      return;
    }
    last_camera_ns_ = stamp;
    camera_out_.publish(camera_msg_);
    ++camera_images_;
  }

  void on_overlay(const msg::CompressedImage& o) {
    overlay_msg_.timestamp(foxglove_time(stamp_ns(o.header())));
    overlay_msg_.frame_id(o.header().frame_id().empty() ? std::string(vision::kCameraFrame)
                                                        : o.header().frame_id());
    overlay_msg_.format(o.format());
    overlay_msg_.data().assign(o.data().begin(), o.data().end());
    overlay_out_.publish(overlay_msg_);
    ++overlay_images_;
  }

  Context& ctx_;
  Publisher<fg::FrameTransforms> transforms_out_;
  Publisher<fg::SceneUpdate> entities_out_, path_out_;
  Publisher<fg::CompressedImage> camera_out_, overlay_out_;
  std::int64_t image_period_ns_;
  int jpeg_quality_;
  double force_scale_;
  execution::ForceLaw law_;
  Eigen::Vector3d master_at_[2];
  Eigen::Quaterniond master_turn_[2];
  Eigen::Isometry3d camera_ = Eigen::Isometry3d::Identity();
  bool have_camera_ = false;
  const Rig rig_ = rig_of(ctx_.param<std::string>("rig"));

  msg::RobotState robot_;
  msg::MasterState masters_;
  msg::HapticForce force_;
  msg::ArbiterState arbiter_;
  std::int64_t steady_ns() const { return ctx_.steady_now().count(); }
  bool arbiter_alive() const {
    return have_arbiter_ && steady_ns() - arbiter_heard_ns_ <= console_timeout_ns_;
  }
  std::int64_t arbiter_heard_ns_ = 0, console_timeout_ns_ = 0;
  msg::Landmarks landmarks_;
  bool have_robot_ = false, have_masters_ = false, have_force_ = false, have_arbiter_ = false,
       have_landmarks_ = false;

  // Every callback and timer runs on the component's own thread, one at a time: nothing here
  // is shared across threads.
  std::array<execution::ArmPath, 2> paths_;
  std::uint64_t path_stamp_ = 0;
  bool have_path_ = false;
  std::int64_t last_camera_ns_ = -1;
  cv::Mat image_;
  fg::CompressedImage camera_msg_, overlay_msg_;
  std::uint64_t updates_ = 0, path_updates_ = 0, camera_images_ = 0, overlay_images_ = 0,
                bad_images_ = 0;
};

}  // namespace hubot::components

HUBOT_REGISTER_COMPONENT(hubot::components::Scene)
