// camera: the stereo endoscope's images onto camera/stereo, stamped at capture. Sources: two
// V4L2 devices (or one side-by-side stereo device, split in half), a pair of video files, or
// two folders of images — devices and files through cv::VideoCapture, the same code path.
// A device is /dev/videoN, N, or any path to one (better its /dev/v4l/by-id/ name, which stays
// with the camera whatever port it is in). Frame rate, resolution, pixel format, buffers,
// exposure and white balance are parameters; images go raw (bgr8) or as JPEG (a pair at 30 Hz
// then fits a 100 Mbit/s link to the vision machine).
//
// A device's frame is stamped with its V4L2 buffer's capture time (capture.hpp), and a pair
// whose two frames were taken further apart than `max_skew` is dropped and counted. A device
// that stops delivering frames is looked for again every second (nothing is published
// meanwhile: the arbiter is fully manual without landmarks). A source that cannot be opened
// stops the launch before anything runs; a frame of another size than the first (or the one
// asked for) is refused and ends the launch with the reason; a file that ends ends the launch
// (or starts again, `loop`).
#include <spdlog/spdlog.h>
#include <sys/stat.h>

#include <algorithm>
#include <filesystem>
#include <hubot/idl/msgs.hpp>
#include <hubot/idl/topics.hpp>
#include <hubot/runtime/component.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>
#include <optional>

#include "hubot/vision/calibration.hpp"
#include "hubot/vision/capture.hpp"
#include "hubot/vision/image_codec.hpp"

namespace hubot::components {

namespace {

bool is_folder(const std::string& p) {
  struct stat s {};
  return ::stat(p.c_str(), &s) == 0 && S_ISDIR(s.st_mode);
}

/// A V4L2 device: "/dev/videoN" or just "N".
std::optional<int> device_index(const std::string& p) {
  std::string digits = p;
  if (p.rfind("/dev/video", 0) == 0) digits = p.substr(10);
  if (digits.empty() ||
      !std::all_of(digits.begin(), digits.end(), [](char c) { return c >= '0' && c <= '9'; }))
    return std::nullopt;
  return std::stoi(digits);
}

bool is_character_device(const std::string& p) {
  struct stat s {};
  return ::stat(p.c_str(), &s) == 0 && S_ISCHR(s.st_mode);
}

/// What is asked of a device, at open and at every reopen.
struct DeviceSettings {
  int width = 0, height = 0;
  double fps = 0, exposure = -1, white_balance = -1;
  std::string fourcc;
  int buffers = 0;
};

/// One source of images: a device or a video file (cv::VideoCapture), or a folder of images.
class Source {
 public:
  Source(const std::string& what, const std::string& where, const DeviceSettings& settings,
         spdlog::logger& log)
      : what_(what), where_(where), settings_(settings), log_(log) {
    if (is_folder(where)) {
      for (const auto& e : std::filesystem::directory_iterator(where))
        if (vision::is_image_file(e.path().string())) files_.push_back(e.path().string());
      std::sort(files_.begin(), files_.end());
      if (files_.empty())
        throw std::invalid_argument(what + ": the folder " + where +
                                    " holds no images (.png, .jpg, .bmp, .tif, .ppm)");
      return;
    }
    if (device_index(where) || is_character_device(where)) {
      device_ = true;
      if (!open_device())
        throw std::invalid_argument(what + ": cannot open the V4L2 device " + where +
                                    " (not there, or busy)");
      return;
    }
    struct stat s {};
    if (::stat(where.c_str(), &s) != 0)
      throw std::invalid_argument(
          what + ": " + where +
          " does not exist (a video file, a folder of images or a V4L2 device)");
    if (!capture_.open(where, cv::CAP_FFMPEG) && !capture_.open(where))
      throw std::invalid_argument(what + ": " + where + " cannot be opened as a video");
  }

  bool device() const { return device_; }
  const std::string& what() const { return what_; }
  const std::string& where() const { return where_; }

  /// Opens the device (again) with the settings; false if it is not there.
  bool open_device() {
    capture_.release();
    const auto index = device_index(where_);
    if (!(index ? capture_.open(*index, cv::CAP_V4L2) : capture_.open(where_, cv::CAP_V4L2)))
      return false;
    auto ask = [&](int prop, double value, const char* name) {
      if (!capture_.set(prop, value))
        log_.warn("{} ({}): the device does not take {} = {}", what_, where_, name, value);
    };
    if (!settings_.fourcc.empty()) {
      const auto& f = settings_.fourcc;
      ask(cv::CAP_PROP_FOURCC, cv::VideoWriter::fourcc(f[0], f[1], f[2], f[3]), "fourcc");
    }
    if (settings_.width > 0) ask(cv::CAP_PROP_FRAME_WIDTH, settings_.width, "width");
    if (settings_.height > 0) ask(cv::CAP_PROP_FRAME_HEIGHT, settings_.height, "height");
    if (settings_.fps > 0) ask(cv::CAP_PROP_FPS, settings_.fps, "rate");
    if (settings_.buffers > 0) ask(cv::CAP_PROP_BUFFERSIZE, settings_.buffers, "buffers");
    if (settings_.exposure >= 0) {
      ask(cv::CAP_PROP_AUTO_EXPOSURE, 1, "manual exposure");  // V4L2: 1 manual, 3 aperture priority
      ask(cv::CAP_PROP_EXPOSURE, settings_.exposure, "exposure");
    }
    if (settings_.white_balance >= 0) {
      ask(cv::CAP_PROP_AUTO_WB, 0, "fixed white balance");
      ask(cv::CAP_PROP_WB_TEMPERATURE, settings_.white_balance, "white_balance");
    }
    return true;
  }

  /// Grabs the next frame (both sources grab before either decodes: the pair is close in time).
  bool grab() {
    if (!files_.empty()) return next_ < files_.size();
    return capture_.grab();
  }
  /// A device's grabbed frame's capture time on the monotonic clock (its V4L2 buffer's), or 0.
  std::int64_t buffer_time_ns() {
    if (!device_) return 0;
    return static_cast<std::int64_t>(capture_.get(cv::CAP_PROP_POS_MSEC) * 1e6);
  }
  /// The grabbed frame, 8-bit BGR; empty at the end.
  cv::Mat retrieve() {
    cv::Mat m;
    if (!files_.empty()) {
      try {
        return vision::read_image_file(files_[next_++]);
      } catch (const vision::VisionError& e) {
        throw std::runtime_error(what_ + ": " + e.what());
      }
    }
    capture_.retrieve(m);
    return m;
  }
  void rewind() {
    next_ = 0;
    if (files_.empty()) capture_.set(cv::CAP_PROP_POS_FRAMES, 0);
  }

 private:
  std::string what_, where_;
  DeviceSettings settings_;
  spdlog::logger& log_;
  bool device_ = false;
  cv::VideoCapture capture_;
  std::vector<std::string> files_;
  std::size_t next_ = 0;
};

}  // namespace

class Camera : public Component {
 public:
  static ComponentSpec spec() {
    return ComponentSpec("camera",
                         "The stereo endoscope: two devices, a side-by-side device, two video "
                         "files or two image folders")
        .output(topics::camera_stereo, "sensor", "the stereo pair, stamped at capture")
        .param_string("left", "",
                      "left source: /dev/videoN (or N), a video file, or a folder of images")
        .param_string("right", "", "right source, of the same kind (empty with side_by_side)")
        .param_bool("side_by_side", false,
                    "one source whose frames hold the left image in their left half")
        .param_double("rate", 30.0, "Hz", {1.0, 240.0}, "frames per second")
        .param_int("width", 0, "px", {0, 16384},
                   "image width (asked of a device; checked on every frame; 0: the first frame's)")
        .param_int("height", 0, "px", {0, 16384}, "image height (likewise)")
        .param_double("exposure", -1.0, "", {-1.0, 100000.0},
                      "a device's exposure (V4L2 units), locked; -1 automatic")
        .param_double("white_balance", -1.0, "K", {-1.0, 15000.0},
                      "a device's white balance, locked; -1 automatic")
        .param_string("fourcc", "",
                      "a device's pixel format (MJPG, YUYV, ...); empty: the device's own")
        .param_int("buffers", 0, "", {0, 32},
                   "a device's queue of buffers (fewer: fresher frames); 0: OpenCV's")
        .param_double(
            "max_skew", 0.015, "s", {0.0, 1.0},
            "two devices' frames taken further apart: the pair is dropped (half a frame at 30 Hz)")
        .param_int("jpeg_quality", 0, "", {0, 100}, "0: raw bgr8 images; else JPEG of this quality")
        // Bandwidth: a size of 0 (the first frame's) is taken as 640 x 480 for planning.
        .rate(topics::camera_stereo,
              [](const ParamMap& p) {
                const auto w = std::get<std::int64_t>(p.at("width")),
                           h = std::get<std::int64_t>(p.at("height"));
                return PortRate{
                    std::get<double>(p.at("rate")),
                    {},
                    2 * vision::image_bytes(
                            w ? static_cast<int>(w) : 640, h ? static_cast<int>(h) : 480,
                            static_cast<int>(std::get<std::int64_t>(p.at("jpeg_quality"))))};
              })
        .param_bool("loop", false,
                    "files and folders: start again at the end (else the launch ends there)")
        .run_on_own_thread();
  }

  explicit Camera(Context& ctx)
      : ctx_(ctx),
        out_(ctx.publisher(topics::camera_stereo)),
        side_by_side_(ctx.param<bool>("side_by_side")),
        width_(static_cast<int>(ctx.param<std::int64_t>("width"))),
        height_(static_cast<int>(ctx.param<std::int64_t>("height"))),
        jpeg_(static_cast<int>(ctx.param<std::int64_t>("jpeg_quality"))),
        loop_(ctx.param<bool>("loop")),
        max_skew_ns_(static_cast<std::int64_t>(ctx.param<double>("max_skew") * 1e9)) {
    const std::string left = ctx.param<std::string>("left"),
                      right = ctx.param<std::string>("right");
    const double rate = ctx.param<double>("rate");
    if (left.empty()) throw std::invalid_argument("parameter 'left': no source given");
    if (side_by_side_ && !right.empty())
      throw std::invalid_argument("parameter 'right': a side-by-side source has no right source");
    if (!side_by_side_ && right.empty())
      throw std::invalid_argument("parameter 'right': no source given (or side_by_side: true)");
    DeviceSettings settings{side_by_side_ && width_ > 0 ? 2 * width_ : width_,
                            height_,
                            rate,
                            ctx.param<double>("exposure"),
                            ctx.param<double>("white_balance"),
                            ctx.param<std::string>("fourcc"),
                            static_cast<int>(ctx.param<std::int64_t>("buffers"))};
    if (!settings.fourcc.empty() && settings.fourcc.size() != 4)
      throw std::invalid_argument("parameter 'fourcc': '" + settings.fourcc +
                                  "' is not four characters (MJPG, YUYV, ...)");
    sources_.emplace_back("left", left, settings, ctx.log());
    settings.width = width_;
    if (!side_by_side_) sources_.emplace_back("right", right, settings, ctx.log());
    if (!side_by_side_ && sources_[0].device() != sources_[1].device())
      throw std::invalid_argument("parameters 'left' and 'right': one is a device, the other not");
    frame_.header().frame_id(vision::kCameraFrame);
    ctx.timer(
        std::chrono::nanoseconds(static_cast<std::int64_t>(1e9 / rate)), [this] { capture(); },
        "frame");
    if (sources_[0].device())
      ctx.timer(
          std::chrono::seconds(1), [this] { reconnect(); }, "reconnect");
  }

 private:
  /// The next pair; false at the end of a source.
  bool read(cv::Mat (&images)[2]) {
    bool grabbed = true;
    for (auto& s : sources_) grabbed = s.grab() && grabbed;
    if (grabbed)
      for (std::size_t i = 0; i < sources_.size(); ++i) images[i] = sources_[i].retrieve();
    return grabbed && !images[0].empty() && (side_by_side_ || !images[1].empty());
  }

  /// A device's frame time: its buffer's, on the wall clock; else `arrival`.
  std::int64_t frame_time(Source& s, std::int64_t arrival) {
    const auto t =
        vision::wall_of_buffer(s.buffer_time_ns(), ctx_.steady_now().count(), ctx_.now().count());
    if (!t) {
      if (!untimed_.value())
        ctx_.log().warn("{} ({}): its frames carry no capture time: stamped on arrival", s.what(),
                        s.where());
      untimed_.add();
    }
    return t.value_or(arrival);
  }

  void capture() {
    if (ended_ || lost_) return;
    const auto arrival = ctx_.now().count();
    cv::Mat images[2];
    bool got = read(images);
    if (!got && !sources_[0].device() && loop_ && frames_ > 0) {
      for (auto& s : sources_) s.rewind();
      got = read(images);
    }
    if (!got) {
      if (sources_[0].device()) {
        lost_ = true;
        lost_count_.add();
        ctx_.log().error(
            "the camera stopped delivering frames after {}: looking for it again every second "
            "(no images meanwhile: without landmarks the arbiter is fully manual)",
            frames_);
      } else {
        ended_ = true;
        ctx_.log().info("end of the images after {} frames", frames_);
        ctx_.request_shutdown("the camera's files ended after " + std::to_string(frames_) +
                              " frames");
      }
      return;
    }
    std::int64_t stamp = arrival;
    if (sources_[0].device()) {
      const std::int64_t left = frame_time(sources_[0], arrival);
      const std::int64_t right = side_by_side_ ? left : frame_time(sources_[1], arrival);
      const auto pair = vision::pair_time(left, right, max_skew_ns_);
      if (!pair.in_step) {
        if (!out_of_step_.value())
          ctx_.log().warn(
              "a stereo pair's frames were taken {:.1f} ms apart (max_skew {:.1f} ms): dropped, "
              "and every such pair",
              static_cast<double>(pair.skew_ns) * 1e-6, static_cast<double>(max_skew_ns_) * 1e-6);
        out_of_step_.add();
        return;
      }
      stamp = pair.stamp_ns;
    }
    if (side_by_side_) {
      if (images[0].cols % 2 != 0)
        return refuse("a side-by-side frame of odd width " + std::to_string(images[0].cols));
      const int half = images[0].cols / 2;
      images[1] = images[0](cv::Rect(half, 0, half, images[0].rows)).clone();
      images[0] = images[0](cv::Rect(0, 0, half, images[0].rows)).clone();
    }
    if (width_ == 0) width_ = images[0].cols;
    if (height_ == 0) height_ = images[0].rows;
    for (int i = 0; i < 2; ++i)
      if (images[i].cols != width_ || images[i].rows != height_ || images[i].type() != CV_8UC3)
        return refuse(std::string(i == 0 ? "left" : "right") + " frame " +
                      std::to_string(frames_ + 1) + " is " + std::to_string(images[i].cols) + "x" +
                      std::to_string(images[i].rows) + " px, expected " + std::to_string(width_) +
                      "x" + std::to_string(height_));
    ++frames_;
    set_stamp(frame_.header(), static_cast<std::uint64_t>(stamp));
    frame_.header().seq(frames_);
    vision::to_image_msg(images[0], jpeg_, frame_.left());
    vision::to_image_msg(images[1], jpeg_, frame_.right());
    out_.publish(frame_);
  }

  /// A device that stopped: opened again, with its settings, once it is back.
  void reconnect() {
    if (!lost_) return;
    for (auto& s : sources_)
      if (!s.open_device()) return;
    lost_ = false;
    ctx_.log().info("the camera is back after {} frames", frames_);
  }

  /// A frame that cannot be used: nothing more is published, and the launch ends with why.
  void refuse(const std::string& why) {
    ended_ = true;
    ctx_.report_failure(why);
    ctx_.request_shutdown(why);
  }

  Context& ctx_;
  Publisher<msg::StereoImage> out_;
  bool side_by_side_;
  int width_, height_, jpeg_;
  bool loop_;
  std::int64_t max_skew_ns_;
  std::vector<Source> sources_;
  msg::StereoImage frame_;
  std::uint32_t frames_ = 0;
  bool ended_ = false, lost_ = false;
  Counter lost_count_ = ctx_.counter("camera lost");
  Counter out_of_step_ = ctx_.counter("pairs out of step");
  Counter untimed_ = ctx_.counter("frames stamped on arrival");
};

}  // namespace hubot::components

HUBOT_REGISTER_COMPONENT(hubot::components::Camera)
