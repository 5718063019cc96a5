// sim_camera: the simulated stereo endoscope. On either clock, at its frame rate, it renders
// what a calibrated stereo endoscope sees of the simulated rig — the tool markers where the
// robot says its tools are (robot/measured_cp), the site markers where the sites are — through
// the true calibration and hand–eye transforms (the simulator's own, or files), with lens
// distortion, sensor noise, lighting that varies and occlusion when a tool passes in front of
// a site, and publishes the pair on camera/stereo like the camera component does. In chessboard
// mode it shows a chessboard at a series of poses instead (and can write them as image files),
// so `hubot calibrate stereo` can be tried end to end in simulation. The rendering is
// hubot::vision::EndoscopeRenderer.
#include <chrono>
#include <cmath>
#include <filesystem>
#include <hubot/core/rig_file.hpp>
#include <hubot/idl/msg_eigen.hpp>
#include <hubot/idl/msgs.hpp>
#include <hubot/idl/topics.hpp>
#include <hubot/runtime/component.hpp>
#include <numbers>
#include <opencv2/imgcodecs.hpp>
#include <optional>

#include "hubot/vision/image_codec.hpp"
#include "hubot/vision/render.hpp"
#include "hubot/vision/simulated_endoscope.hpp"

namespace hubot::components {

using namespace hubot::vision;

class SimCamera : public Component {
 public:
  static ComponentSpec spec() {
    return ComponentSpec("sim_camera", "A simulated stereo endoscope looking at the simulated rig")
        .optional_input(topics::robot_measured_cp, "sensor",
                        "where the tools (and their markers) are")
        .output(topics::camera_stereo, "sensor", "the stereo pair, stamped at capture")
        .param_double("rate", 30.0, "Hz", {1.0, 120.0}, "frames per second")
        .param_string("calibration", "",
                      "the true stereo calibration file (empty: the simulator's own)")
        .param_string("hand_eye", "", "the true hand-eye file (empty: the simulator's own)")
        .rig()
        .param_doubles("site2", {0.05, 0.06, -0.12}, "m", {-1.0, 1.0},
                       "site landmark 2 (red), task frame", 3)
        .param_doubles("site3", {0.05, -0.04, -0.12}, "m", {-1.0, 1.0},
                       "site landmark 3 (blue), task frame", 3)
        .param_double("marker_radius", kSimulatedMarkerRadius, "m", {0.0005, 0.02},
                      "radius of the marker spheres")
        .param_double("noise", 2.0, "", {0.0, 50.0},
                      "sensor noise, standard deviation [grey levels]")
        .param_double("light_variation", 0.1, "", {0.0, 0.5},
                      "relative swing of the light (slow, plus flicker)")
        .param_int("jpeg_quality", 0, "", {0, 100}, "0: raw bgr8 images; else JPEG of this quality")
        .rate(topics::camera_stereo,
              [](const ParamMap& p) {
                return PortRate{
                    std::get<double>(p.at("rate")),
                    {},
                    2 * vision::image_bytes(
                            vision::kSimulatedWidth, vision::kSimulatedHeight,
                            static_cast<int>(std::get<std::int64_t>(p.at("jpeg_quality"))))};
              })
        .param_int("seed", 1, "", {0, 1000000}, "background texture and noise")
        .param_int("chessboard_cols", 0, "", {0, 40},
                   "chessboard mode: inner corners across (0: the rig)")
        .param_int("chessboard_rows", 6, "", {2, 40}, "chessboard mode: inner corners down")
        .param_double("square_mm", 5.0, "mm", {0.5, 100.0}, "chessboard mode: square size")
        .param_int("views", 20, "", {1, 1000},
                   "chessboard mode: poses shown, one per frame, then the launch ends")
        .param_string("write_images", "",
                      "also write each frame as DIR/left/NNN.png and DIR/right/NNN.png")
        .run_on_own_thread();
  }

  explicit SimCamera(Context& ctx)
      : ctx_(ctx),
        out_(ctx.publisher(topics::camera_stereo)),
        truth_(calibration(ctx)),
        task_to_camera_(camera_to_task(ctx.param<std::string>("hand_eye").empty()
                                           ? simulated_hand_eye()
                                           : load_hand_eye(ctx.param<std::string>("hand_eye")),
                                       rig_of(ctx.param<std::string>("rig")), "the true hand-eye")
                            .inverse()),
        renderer_(truth_, static_cast<std::uint64_t>(ctx.param<std::int64_t>("seed"))),
        radius_(ctx.param<double>("marker_radius")),
        light_variation_(ctx.param<double>("light_variation")),
        jpeg_(static_cast<int>(ctx.param<std::int64_t>("jpeg_quality"))),
        cols_(static_cast<int>(ctx.param<std::int64_t>("chessboard_cols"))),
        rows_(static_cast<int>(ctx.param<std::int64_t>("chessboard_rows"))),
        square_(ctx.param<double>("square_mm") * 1e-3),
        write_(ctx.param<std::string>("write_images")),
        rng_(static_cast<std::uint64_t>(ctx.param<std::int64_t>("seed")) + 1) {
    options_.noise = ctx.param<double>("noise");
    const char* names[2] = {"site2", "site3"};
    for (int s = 0; s < 2; ++s) {
      const auto v = ctx.param<std::vector<double>>(names[s]);
      sites_[s] = Eigen::Vector3d(v[0], v[1], v[2]);
    }
    if (cols_ > 0) {
      if (cols_ == rows_)
        throw std::invalid_argument(
            "chessboard_cols and chessboard_rows must differ (the board's turn must be seen)");
      views_ = chessboard_views(static_cast<int>(ctx.param<std::int64_t>("views")), cols_, rows_,
                                square_);
    }
    if (!write_.empty()) {
      std::filesystem::create_directories(std::filesystem::path(write_) / "left");
      std::filesystem::create_directories(std::filesystem::path(write_) / "right");
    }
    frame_.header().frame_id(kCameraFrame);
    ctx.subscribe(topics::robot_measured_cp, [this](const msg::RobotState& s) {
      if (!s.valid()) return;
      const auto tools = tools_of(s);
      for (std::size_t a = 0; a < 2; ++a) tools_[a] = tools[a].position;
    });
    const auto period =
        std::chrono::nanoseconds(static_cast<std::int64_t>(1e9 / ctx.param<double>("rate")));
    ctx.timer(
        period, [this] { capture(); }, "frame");
  }

 private:
  static StereoCalibration calibration(Context& ctx) {
    const std::string file = ctx.param<std::string>("calibration");
    return file.empty() ? simulated_stereo_calibration() : load_stereo_calibration(file);
  }

  // The light's swing starts with the graph, whatever the clock's origin.
  void on_start() override { start_ = ctx_.now(); }

  void capture() {
    const auto stamp = static_cast<std::uint64_t>(ctx_.now().count());
    const double t = std::chrono::duration<double>(ctx_.now() - start_).count();
    // The light: a slow swing and a little flicker.
    std::uniform_real_distribution<double> flicker(-0.25, 0.25);
    options_.light =
        1.0 + light_variation_ * (std::sin(2 * std::numbers::pi * t / 7.0) + flicker(rng_));
    if (cols_ > 0) {
      if (next_view_ >= views_.size()) return;
      renderer_.render_chessboard(views_[next_view_], cols_, rows_, square_, options_, left_,
                                  right_);
      if (++next_view_ == views_.size())
        ctx_.request_shutdown(std::to_string(views_.size()) + " chessboard views shown");
    } else {
      spheres_.clear();
      for (int s = 0; s < 2; ++s)
        spheres_.push_back({task_to_camera_ * sites_[s], radius_, marker_paint(2 + s)});
      for (int a = 0; a < 2; ++a)
        if (tools_[a]) spheres_.push_back({task_to_camera_ * *tools_[a], radius_, marker_paint(a)});
      renderer_.render(spheres_, options_, left_, right_);
    }
    ++seq_;
    if (!write_.empty()) {
      char name[32];
      std::snprintf(name, sizeof name, "%03u.png", seq_);
      const auto dir = std::filesystem::path(write_);
      if (!cv::imwrite((dir / "left" / name).string(), left_) ||
          !cv::imwrite((dir / "right" / name).string(), right_))
        ctx_.report_failure("cannot write the images into " + write_);
    }
    set_stamp(frame_.header(), stamp);
    frame_.header().seq(seq_);
    to_image_msg(left_, jpeg_, frame_.left());
    to_image_msg(right_, jpeg_, frame_.right());
    out_.publish(frame_);
  }

  Context& ctx_;
  Publisher<msg::StereoImage> out_;
  StereoCalibration truth_;
  Eigen::Isometry3d task_to_camera_;  // the truth: where the camera is
  EndoscopeRenderer renderer_;
  double radius_, light_variation_;
  int jpeg_, cols_, rows_;
  double square_;
  std::string write_;
  std::mt19937_64 rng_;
  std::chrono::nanoseconds start_{0};
  RenderOptions options_;
  Eigen::Vector3d sites_[2];
  std::optional<Eigen::Vector3d> tools_[2];
  std::vector<Eigen::Isometry3d> views_;
  std::size_t next_view_ = 0;
  std::vector<Sphere> spheres_;
  cv::Mat left_, right_;
  msg::StereoImage frame_;
  std::uint32_t seq_ = 0;
};

}  // namespace hubot::components

HUBOT_REGISTER_COMPONENT(hubot::components::SimCamera)
