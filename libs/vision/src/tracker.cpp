#include "hubot/vision/tracker.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace hubot::vision {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::vector<MarkerColour> by_id(std::vector<MarkerColour> c) {
  std::sort(c.begin(), c.end(),
            [](const MarkerColour& a, const MarkerColour& b) { return a.id < b.id; });
  return c;
}
}  // namespace

void check_image(const cv::Mat& image, const StereoCalibration& c, const std::string& what) {
  if (image.empty()) throw VisionError(what + ": empty image");
  if (image.type() != CV_8UC3) throw VisionError(what + ": not an 8-bit, 3-channel (BGR) image");
  if (image.cols != c.width || image.rows != c.height)
    throw VisionError(what + ": " + std::to_string(image.cols) + "x" + std::to_string(image.rows) +
                      " px, the stereo calibration is for " + std::to_string(c.width) + "x" +
                      std::to_string(c.height));
}

LandmarkTracker::LandmarkTracker(const StereoCalibration& calibration,
                                 std::vector<MarkerColour> colours, TrackerOptions options,
                                 std::optional<Eigen::Isometry3d> camera_to_task)
    : geometry_(calibration),
      detectors_{MarkerDetector(by_id(colours), options.detect),
                 MarkerDetector(by_id(colours), options.detect)},
      o_(options),
      camera_to_task_(std::move(camera_to_task)) {
  if (!(o_.min_depth > 0) || !(o_.max_depth > o_.min_depth))
    throw VisionError("the tracker's depth range must be 0 < min < max");
  if (!(o_.max_epipolar_px > 0)) throw VisionError("the tracker's max_epipolar_px must be above 0");
  for (double s : o_.smoothing_s)
    if (!(s >= 0) || !std::isfinite(s))
      throw VisionError("a smoothing time constant must be finite and >= 0");
  out_.resize(detectors_[0].colours().size());
  last_t_.assign(out_.size(), kNaN);
}

const std::vector<Landmark>& LandmarkTracker::track(const cv::Mat& left, const cv::Mat& right,
                                                    double t) {
  const StereoCalibration& c = geometry_.calibration();
  check_image(left, c, "the left image");
  check_image(right, c, "the right image");
  const auto& lb = detectors_[0].detect(left);
  const auto& rb = detectors_[1].detect(right);
  const double d_min = geometry_.disparity_at(o_.max_depth),
               d_max = geometry_.disparity_at(o_.min_depth);
  const auto& colours = detectors_[0].colours();
  for (std::size_t k = 0; k < colours.size(); ++k) {
    Landmark& out = out_[k];
    const int id = colours[k].id;
    out.id = id;
    // The best pair along the epipolar line: rows that agree, a disparity in range, sizes alike.
    double best_score = std::numeric_limits<double>::infinity();
    std::optional<StereoPoint> best;
    const Blob *bl = nullptr, *br = nullptr;
    for (const Blob& a : lb[k])
      for (const Blob& b : rb[k]) {
        const auto p = geometry_.triangulate(a.centre, b.centre);
        if (!p || p->epipolar_px > o_.max_epipolar_px || p->disparity_px < d_min ||
            p->disparity_px > d_max)
          continue;
        const double size = std::min(a.radius, b.radius) / std::max(a.radius, b.radius);
        const double score = p->epipolar_px / o_.max_epipolar_px + (1 - size);
        if (score < best_score) best_score = score, best = p, bl = &a, br = &b;
      }
    double confidence = 0;
    if (best) {
      const double size = std::min(bl->radius, br->radius) / std::max(bl->radius, br->radius);
      confidence = std::min(bl->roundness, br->roundness) *
                   std::min(bl->visible_edge, br->visible_edge) * size *
                   (1 - 0.5 * best->epipolar_px / o_.max_epipolar_px);
      confidence = std::clamp(confidence, 0.0, 1.0);
    }
    if (!best || confidence < o_.min_confidence) {
      out.position = out.camera = Eigen::Vector3d::Constant(kNaN);
      out.confidence = 0;
      last_t_[k] = kNaN;
      continue;
    }
    const double tau = id >= 0 && id < 4 ? o_.smoothing_s[static_cast<std::size_t>(id)] : 0.0;
    Eigen::Vector3d p = best->position;
    if (tau > 0 && std::isfinite(last_t_[k]) && t > last_t_[k]) {
      const double alpha = 1 - std::exp(-(t - last_t_[k]) / tau);
      p = out.camera + alpha * (p - out.camera);
    }
    last_t_[k] = t;
    out.camera = p;
    out.confidence = confidence;
    // Tools and sites alike into the one task frame.
    out.position = camera_to_task_ ? Eigen::Vector3d(*camera_to_task_ * p) : p;
  }
  return out_;
}

}  // namespace hubot::vision
