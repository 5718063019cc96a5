// camera: the stereo endoscope's images onto camera/stereo, stamped at capture. Sources: two
// V4L2 devices (or one side-by-side stereo device, split in half), a pair of video files, or
// two folders of images — devices and files through cv::VideoCapture, the same code path.
// Frame rate, resolution and exposure are parameters; images go raw (bgr8) or as JPEG (a pair
// at 30 Hz then fits a 100 Mbit/s link to the vision machine). A source that cannot be opened
// stops the launch before anything runs; a frame of another size than the first (or the one
// asked for) is refused and ends the launch with the reason; a file that ends ends the launch
// (or starts again, `loop`).
#include <sys/stat.h>

#include <algorithm>
#include <filesystem>
#include <optional>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>
#include <spdlog/spdlog.h>

#include <hubot/component.hpp>
#include <hubot/msgs.hpp>
#include <hubot/topics.hpp>

#include "hubot/vision/calibration.hpp"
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
  if (digits.empty() || !std::all_of(digits.begin(), digits.end(), [](char c) { return c >= '0' && c <= '9'; })) return std::nullopt;
  return std::stoi(digits);
}

/// One source of images: a device or a video file (cv::VideoCapture), or a folder of images.
class Source {
 public:
  Source(const std::string& what, const std::string& where, int width, int height, double fps, double exposure)
      : what_(what), where_(where) {
    if (is_folder(where)) {
      for (const auto& e : std::filesystem::directory_iterator(where))
        if (vision::is_image_file(e.path().string())) files_.push_back(e.path().string());
      std::sort(files_.begin(), files_.end());
      if (files_.empty()) throw std::invalid_argument(what + ": the folder " + where + " holds no images (.png, .jpg, .bmp, .tif, .ppm)");
      return;
    }
    if (const auto index = device_index(where)) {
      device_ = true;
      if (!capture_.open(*index, cv::CAP_V4L2))
        throw std::invalid_argument(what + ": cannot open the V4L2 device " + where + " (not there, or busy)");
      if (width > 0) capture_.set(cv::CAP_PROP_FRAME_WIDTH, width);
      if (height > 0) capture_.set(cv::CAP_PROP_FRAME_HEIGHT, height);
      if (fps > 0) capture_.set(cv::CAP_PROP_FPS, fps);
      if (exposure >= 0) {
        capture_.set(cv::CAP_PROP_AUTO_EXPOSURE, 1);  // V4L2: 1 manual, 3 aperture priority
        capture_.set(cv::CAP_PROP_EXPOSURE, exposure);
      }
      return;
    }
    struct stat s {};
    if (::stat(where.c_str(), &s) != 0) throw std::invalid_argument(what + ": " + where + " does not exist (a video file, a folder of images or a V4L2 device)");
    if (!capture_.open(where, cv::CAP_FFMPEG) && !capture_.open(where))
      throw std::invalid_argument(what + ": " + where + " cannot be opened as a video");
  }

  bool device() const { return device_; }
  const std::string& where() const { return where_; }

  /// Grabs the next frame (both sources grab before either decodes: the pair is close in time).
  bool grab() {
    if (!files_.empty()) return next_ < files_.size();
    return capture_.grab();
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
  bool device_ = false;
  cv::VideoCapture capture_;
  std::vector<std::string> files_;
  std::size_t next_ = 0;
};

}  // namespace

class Camera : public Component {
 public:
  static ComponentSpec spec() {
    return ComponentSpec("camera", "The stereo endoscope: two devices, a side-by-side device, two video files or two image folders")
        .output(topics::camera_stereo, "sensor", "the stereo pair, stamped at capture")
        .param_string("left", "", "left source: /dev/videoN (or N), a video file, or a folder of images")
        .param_string("right", "", "right source, of the same kind (empty with side_by_side)")
        .param_bool("side_by_side", false, "one source whose frames hold the left image in their left half")
        .param_double("rate", 30.0, "Hz", {1.0, 240.0}, "frames per second")
        .param_int("width", 0, "px", {0, 16384}, "image width (asked of a device; checked on every frame; 0: the first frame's)")
        .param_int("height", 0, "px", {0, 16384}, "image height (likewise)")
        .param_double("exposure", -1.0, "", {-1.0, 100000.0}, "a device's exposure (V4L2 units); -1 automatic")
        .param_int("jpeg_quality", 0, "", {0, 100}, "0: raw bgr8 images; else JPEG of this quality")
        // Bandwidth: a size of 0 (the first frame's) is taken as 640 x 480 for planning.
        .rate(topics::camera_stereo, [](const ParamMap& p) {
          const auto w = std::get<std::int64_t>(p.at("width")), h = std::get<std::int64_t>(p.at("height"));
          return PortRate{std::get<double>(p.at("rate")), {},
                          2 * vision::image_bytes(w ? static_cast<int>(w) : 640, h ? static_cast<int>(h) : 480,
                                                  static_cast<int>(std::get<std::int64_t>(p.at("jpeg_quality"))))};
        })
        .param_bool("loop", false, "files and folders: start again at the end (else the launch ends there)")
        .run_on_own_thread();
  }

  explicit Camera(Context& ctx)
      : ctx_(ctx),
        out_(ctx.publisher(topics::camera_stereo)),
        side_by_side_(ctx.param<bool>("side_by_side")),
        width_(static_cast<int>(ctx.param<std::int64_t>("width"))),
        height_(static_cast<int>(ctx.param<std::int64_t>("height"))),
        jpeg_(static_cast<int>(ctx.param<std::int64_t>("jpeg_quality"))),
        loop_(ctx.param<bool>("loop")) {
    const std::string left = ctx.param<std::string>("left"), right = ctx.param<std::string>("right");
    const double rate = ctx.param<double>("rate"), exposure = ctx.param<double>("exposure");
    if (left.empty()) throw std::invalid_argument("parameter 'left': no source given");
    if (side_by_side_ && !right.empty()) throw std::invalid_argument("parameter 'right': a side-by-side source has no right source");
    if (!side_by_side_ && right.empty()) throw std::invalid_argument("parameter 'right': no source given (or side_by_side: true)");
    sources_.emplace_back("left", left, side_by_side_ && width_ > 0 ? 2 * width_ : width_, height_, rate, exposure);
    if (!side_by_side_) sources_.emplace_back("right", right, width_, height_, rate, exposure);
    if (!side_by_side_ && sources_[0].device() != sources_[1].device())
      throw std::invalid_argument("parameters 'left' and 'right': one is a device, the other not");
    frame_.header().frame_id(vision::kCameraFrame);
    ctx.timer(std::chrono::nanoseconds(static_cast<std::int64_t>(1e9 / rate)), [this] { capture(); }, "frame");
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

  void capture() {
    if (ended_) return;
    const auto stamp = static_cast<std::uint64_t>(ctx_.now().count());
    cv::Mat images[2];
    bool got = read(images);
    if (!got && !sources_[0].device() && loop_ && frames_ > 0) {
      for (auto& s : sources_) s.rewind();
      got = read(images);
    }
    if (!got) {
      ended_ = true;
      if (sources_[0].device()) {
        ctx_.report_failure("the camera stopped delivering frames after " + std::to_string(frames_));
        ctx_.request_shutdown("the camera stopped");
      } else {
        ctx_.log().info("end of the images after {} frames", frames_);
        ctx_.request_shutdown("the camera's files ended after " + std::to_string(frames_) + " frames");
      }
      return;
    }
    if (side_by_side_) {
      if (images[0].cols % 2 != 0) return refuse("a side-by-side frame of odd width " + std::to_string(images[0].cols));
      const int half = images[0].cols / 2;
      images[1] = images[0](cv::Rect(half, 0, half, images[0].rows)).clone();
      images[0] = images[0](cv::Rect(0, 0, half, images[0].rows)).clone();
    }
    if (width_ == 0) width_ = images[0].cols;
    if (height_ == 0) height_ = images[0].rows;
    for (int i = 0; i < 2; ++i)
      if (images[i].cols != width_ || images[i].rows != height_ || images[i].type() != CV_8UC3)
        return refuse(std::string(i == 0 ? "left" : "right") + " frame " + std::to_string(frames_ + 1) + " is " +
                      std::to_string(images[i].cols) + "x" + std::to_string(images[i].rows) + " px, expected " +
                      std::to_string(width_) + "x" + std::to_string(height_));
    ++frames_;
    set_stamp(frame_.header(), stamp);
    frame_.header().seq(frames_);
    vision::to_image_msg(images[0], jpeg_, frame_.left());
    vision::to_image_msg(images[1], jpeg_, frame_.right());
    out_.publish(frame_);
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
  std::vector<Source> sources_;
  msg::StereoImage frame_;
  std::uint32_t frames_ = 0;
  bool ended_ = false;
};

}  // namespace hubot::components

HUBOT_REGISTER_COMPONENT(hubot::components::Camera)
