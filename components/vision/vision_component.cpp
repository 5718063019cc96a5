// vision: the stereo endoscope's images → the four markers as landmarks (vision/landmarks, at
// the camera's rate, stamped with the capture time, in the task frame through the hand–eye
// transforms or in the left camera frame without them), and the surgeon's overlay
// (vision/overlay/compressed: the guiding path, the current path points, the mode and the
// rendered forces on the left image). A thin adapter on hubot::vision::LandmarkTracker and
// OverlayPainter; a frame that cannot be used (wrong size, bad encoding) is refused, counted and
// reported as every marker lost — never the last landmarks again.
#include <spdlog/spdlog.h>

#include <chrono>
#include <cmath>
#include <hubot/core/rig_file.hpp>
#include <hubot/idl/msg_eigen.hpp>
#include <hubot/idl/msgs.hpp>
#include <hubot/idl/topics.hpp>
#include <hubot/runtime/component.hpp>
#include <limits>

#include "hubot/vision/image_codec.hpp"
#include "hubot/vision/overlay.hpp"
#include "hubot/vision/tracker.hpp"

namespace hubot::components {

using namespace hubot::vision;

namespace {
std::vector<double> as_params(const HsvRange& r) {
  return {double(r.h_min), double(r.h_max), double(r.s_min),
          double(r.s_max), double(r.v_min), double(r.v_max)};
}
const char* kMarkerParams[4] = {"marker_0", "marker_1", "marker_2", "marker_3"};
}  // namespace

class Vision : public Component {
 public:
  static ComponentSpec spec() {
    auto s =
        ComponentSpec("vision",
                      "Coloured markers tracked in 3-D by the stereo endoscope; the overlay")
            .input(topics::camera_stereo, "sensor", "the stereo pair")
            .optional_input(topics::arbiter_state, "sensor",
                            "the mode and path points, for the overlay")
            .optional_input(topics::learner_guiding_path, "latched", "the path, for the overlay")
            .optional_input(topics::masters_servo_cf, "sensor",
                            "the rendered forces, for the overlay")
            .output(topics::vision_landmarks, "sensor", "markers 0-3 (confidence 0: lost)")
            .output(topics::vision_overlay, "sensor", "the left image with the visual cues, JPEG")
            .param_string("calibration", "",
                          "the stereo calibration file (OpenCV FileStorage: K1 D1 K2 D2 R T)")
            .param_string("hand_eye", "",
                          "the hand-eye file (T_left_camera, T_right_camera); empty: landmarks in "
                          "the left camera frame")
            .rig();
    const auto colours = default_marker_colours();
    for (const auto& c : colours)
      s.param_doubles(kMarkerParams[c.id], as_params(c.ranges[0]), "", {0.0, 255.0},
                      "marker " + std::to_string(c.id) + " (" + c.name +
                          ") HSV range [h_min, h_max, s_min, s_max, v_min, v_max], OpenCV's H "
                          "0-179 (h_min > h_max wraps)",
                      6);
    return s
        .param_doubles("smoothing", {0, 0, 0, 0}, "s", {0.0, 10.0},
                       "per id: smoothing time constant (lag of a steady motion; 0 none)", 4)
        .param_double("max_epipolar_px", 3.0, "px", {0.1, 50.0},
                      "two blobs more rows apart (rectified) do not match")
        .param_double("min_depth", 0.02, "m", {0.001, 10.0}, "nearest a marker can be")
        .param_double("max_depth", 0.30, "m", {0.002, 10.0}, "farthest a marker can be")
        .param_double("min_confidence", 0.3, "", {0.0, 1.0},
                      "below it a marker is lost (a sliver of a hidden marker)")
        .param_bool("overlay", true, "publish the overlay")
        .param_double("overlay_rate", 15.0, "Hz", {0.1, 120.0}, "overlay images per second at most")
        .param_int("overlay_jpeg_quality", 80, "", {1, 100}, "JPEG quality of the overlay")
        // One per stereo pair; four markers take 200 bytes.
        .rate(topics::vision_landmarks,
              [](const ParamMap&) {
                return PortRate{0, std::string(topics::camera_stereo.name), 200};
              })
        // The overlay at its rate, of a 640 x 480 left image (a camera's size for planning).
        .rate(topics::vision_overlay,
              [](const ParamMap& p) {
                return PortRate{
                    std::get<bool>(p.at("overlay")) ? std::get<double>(p.at("overlay_rate")) : 0.0,
                    {},
                    vision::image_bytes(
                        640, 480,
                        static_cast<int>(std::get<std::int64_t>(p.at("overlay_jpeg_quality"))))};
              })
        .param_double("max_force", 3.0, "N", {0.1, 100.0}, "the force a full bar shows")
        .param_double("console_timeout", 0.25, "s", {0.01, 10.0},
                      "no arbiter state (or no force) for this long: the overlay shows NO ARBITER "
                      "(no force), never the last mode")
        .run_on_own_thread();
  }

  explicit Vision(Context& ctx)
      : ctx_(ctx),
        landmarks_out_(ctx.publisher(topics::vision_landmarks)),
        overlay_out_(ctx.publisher(topics::vision_overlay)),
        tracker_(calibration(ctx), colours(ctx), options(ctx), camera_in_task(ctx)),
        painter_(tracker_.geometry(), tracker_.camera_to_task()),
        overlay_(ctx.param<bool>("overlay")),
        overlay_period_ns_(static_cast<std::int64_t>(1e9 / ctx.param<double>("overlay_rate"))),
        jpeg_(static_cast<int>(ctx.param<std::int64_t>("overlay_jpeg_quality"))) {
    state_.max_force = ctx.param<double>("max_force");
    console_timeout_ns_ = static_cast<std::int64_t>(ctx.param<double>("console_timeout") * 1e9);
    landmarks_.header().frame_id(std::string(tracker_.frame()));
    ctx.subscribe(topics::camera_stereo, [this](const msg::StereoImage& s) { on_frame(s); });
    ctx.subscribe(topics::arbiter_state, [this](const msg::ArbiterState& a) { on_arbiter(a); });
    ctx.subscribe(topics::learner_guiding_path, [this](const msg::GuidingPath& p) { on_path(p); });
    ctx.subscribe(topics::masters_servo_cf, [this](const msg::HapticForce& f) {
      for (std::size_t a = 0; a < 2; ++a) state_.force[a] = from_msg(f.force()[a]).norm();
      force_heard_ns_ = steady_ns();
    });
    if (!tracker_.camera_to_task())
      ctx.log().info(
          "no hand-eye file: landmarks in the left camera frame, no path on the overlay");
  }

 private:
  static StereoCalibration calibration(Context& ctx) {
    const std::string file = ctx.param<std::string>("calibration");
    if (file.empty())
      throw std::invalid_argument(
          "parameter 'calibration': the stereo calibration file is needed (hubot calibrate stereo "
          "writes one)");
    return load_stereo_calibration(file);
  }
  /// The camera in the task frame: the hand-eye file through the rig's arm frames, which must
  /// agree.
  static std::optional<Eigen::Isometry3d> camera_in_task(Context& ctx) {
    const std::string file = ctx.param<std::string>("hand_eye");
    if (file.empty()) return std::nullopt;
    return camera_to_task(load_hand_eye(file), rig_of(ctx.param<std::string>("rig")), file);
  }
  static std::vector<MarkerColour> colours(Context& ctx) {
    auto c = default_marker_colours();
    for (auto& m : c) {
      const auto v = ctx.param<std::vector<double>>(kMarkerParams[m.id]);
      for (double x : v)
        if (x != std::floor(x))
          throw std::invalid_argument(std::string("parameter '") + kMarkerParams[m.id] +
                                      "': whole numbers (OpenCV's HSV)");
      m.ranges = {{int(v[0]), int(v[1]), int(v[2]), int(v[3]), int(v[4]), int(v[5])}};
    }
    check_marker_colours(c, "the vision component's marker parameters");
    return c;
  }
  static TrackerOptions options(Context& ctx) {
    TrackerOptions o;
    const auto s = ctx.param<std::vector<double>>("smoothing");
    for (std::size_t i = 0; i < 4; ++i) o.smoothing_s[i] = s[i];
    o.max_epipolar_px = ctx.param<double>("max_epipolar_px");
    o.min_depth = ctx.param<double>("min_depth");
    o.max_depth = ctx.param<double>("max_depth");
    o.min_confidence = ctx.param<double>("min_confidence");
    return o;
  }

  void on_frame(const msg::StereoImage& s) {
    set_stamp(landmarks_.header(), stamp_ns(s.header()));  // the capture time
    landmarks_.header().seq(++seq_);
    landmarks_.items().resize(4);
    const auto start = std::chrono::steady_clock::now();
    bool tracked = false;
    try {
      from_image_msg(s.left(), "the left image", left_);
      from_image_msg(s.right(), "the right image", right_);
      const auto& found =
          tracker_.track(left_, right_, static_cast<double>(stamp_ns(s.header())) * 1e-9);
      tracked = true;
      landmarks_.items().resize(found.size());
      for (std::size_t i = 0; i < found.size(); ++i) {
        auto& item = landmarks_.items()[i];
        item.id(static_cast<std::uint32_t>(found[i].id));
        to_msg(found[i].position, item.position());
        item.confidence(static_cast<float>(found[i].confidence));
        if (found[i].confidence == 0) lost_[static_cast<std::size_t>(found[i].id) & 3].add();
      }
    } catch (const VisionError& e) {
      refused_.add();
      if (refused_.value() == 1 || refused_.value() % 100 == 0)
        ctx_.log().error("frame {} refused: {} ({} so far)", s.header().seq(), e.what(),
                         refused_.value());
      for (std::size_t i = 0; i < landmarks_.items().size(); ++i) {
        auto& item = landmarks_.items()[i];
        item.id(static_cast<std::uint32_t>(i));
        to_msg(Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN()),
               item.position());
        item.confidence(0);
      }
    }
    landmarks_out_.publish(landmarks_);
    track_time_.add(std::chrono::duration_cast<std::chrono::microseconds>(
        std::chrono::steady_clock::now() - start));
    if (overlay_ && tracked && stamp_ns(s.header()) - last_overlay_ns_ >= overlay_period_ns_) {
      last_overlay_ns_ = stamp_ns(s.header());
      // What the console says, only while it says it: its silence (the console, its process or
      // the link gone) shows as such, on this machine's steady clock.
      const std::int64_t now = steady_ns();
      OverlayState shown = state_;
      if (now - arbiter_heard_ns_ > console_timeout_ns_) {
        shown.mode.reset();
        shown.current = {std::nullopt, std::nullopt};
        shown.alarm.clear();
      }
      if (now - force_heard_ns_ > console_timeout_ns_) shown.force = {0, 0};
      painter_.draw(left_, shown);
      set_stamp(overlay_msg_.header(), stamp_ns(s.header()));
      overlay_msg_.header().seq(++overlay_seq_);
      overlay_msg_.header().frame_id(kCameraFrame);
      overlay_msg_.format("jpeg");
      encode_jpeg(left_, jpeg_, overlay_msg_.data());
      overlay_out_.publish(overlay_msg_);
    }
  }

  void on_arbiter(const msg::ArbiterState& a) {
    arbiter_heard_ns_ = steady_ns();
    state_.mode = from_msg(a.mode());
    state_.alarm = a.alarm();
    for (std::size_t i = 0; i < 2; ++i) {
      const Eigen::Vector3d p = from_msg(a.arms()[i].target());
      state_.current[i] = p.allFinite() && p.norm() > 0 ? std::optional(p) : std::nullopt;
    }
  }

  void on_path(const msg::GuidingPath& g) { painter_.set_path(paths_of(g)); }

  Context& ctx_;
  Publisher<msg::Landmarks> landmarks_out_;
  Publisher<msg::CompressedImage> overlay_out_;
  LandmarkTracker tracker_;
  OverlayPainter painter_;
  bool overlay_;
  std::int64_t overlay_period_ns_;
  int jpeg_;
  OverlayState state_;
  std::int64_t steady_ns() const { return ctx_.steady_now().count(); }
  std::int64_t console_timeout_ns_ = 0;
  std::int64_t arbiter_heard_ns_ =
      std::numeric_limits<std::int64_t>::min() / 2;  // never: NO ARBITER
  std::int64_t force_heard_ns_ = std::numeric_limits<std::int64_t>::min() / 2;
  msg::Landmarks landmarks_;
  msg::CompressedImage overlay_msg_;
  cv::Mat left_, right_;  // decoded into, frame after frame
  std::uint32_t seq_ = 0, overlay_seq_ = 0;
  std::int64_t last_overlay_ns_ = std::numeric_limits<std::int64_t>::min() / 2;
  Counter refused_ = ctx_.counter("frames refused (size, encoding)");
  Counter lost_[4] = {
      ctx_.counter("marker 0 lost (frames)"), ctx_.counter("marker 1 lost (frames)"),
      ctx_.counter("marker 2 lost (frames)"), ctx_.counter("marker 3 lost (frames)")};
  Histogram& track_time_ = ctx_.histogram("decode + track", std::chrono::milliseconds(50));
};

}  // namespace hubot::components

HUBOT_REGISTER_COMPONENT(hubot::components::Vision)
