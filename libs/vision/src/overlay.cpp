#include "hubot/vision/overlay.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

namespace hubot::vision {

namespace {
/// The mode's colour (hubot/core/mode.hpp) as OpenCV's BGR.
cv::Scalar band_colour(const std::optional<Mode>& m) {
  const Rgb c = m ? mode_colour(*m) : kNoArbiterColour;
  return {static_cast<double>(c.b), static_cast<double>(c.g), static_cast<double>(c.r)};
}
const cv::Scalar kArm[2] = {{40, 200, 40}, {0, 220, 230}};  // green, yellow (the tool markers)
}  // namespace

OverlayPainter::OverlayPainter(const StereoGeometry& geometry,
                               std::optional<Eigen::Isometry3d> camera_to_task)
    : geometry_(geometry) {
  if (camera_to_task) task_to_camera_ = camera_to_task->inverse();
}

std::optional<Eigen::Vector2d> OverlayPainter::to_image(const Eigen::Vector3d& task) const {
  if (!task_to_camera_) return std::nullopt;
  return geometry_.project(Side::kLeft, *task_to_camera_ * task);
}

void OverlayPainter::set_path(const std::array<ArmPath, 2>& paths) {
  for (std::size_t a = 0; a < 2; ++a) {
    automated_[a].clear();
    for (const auto& p : paths[a]) automated_[a].push_back(p.automated);
    pixels_[a].clear();
    if (!task_to_camera_) continue;
    std::vector<Eigen::Vector3d> camera;
    camera.reserve(paths[a].size());
    for (const auto& p : paths[a]) camera.push_back(*task_to_camera_ * p.position);
    pixels_[a] = geometry_.project(Side::kLeft, camera);
  }
}

void OverlayPainter::draw(cv::Mat& image, const OverlayState& s) const {
  const cv::Rect frame(0, 0, image.cols, image.rows);
  for (int a = 0; a < 2; ++a) {
    const auto& px = pixels_[a];
    for (std::size_t i = 1; i < px.size(); ++i) {
      if (!px[i - 1].allFinite() || !px[i].allFinite()) continue;
      const cv::Point2d p(px[i - 1].x(), px[i - 1].y()), q(px[i].x(), px[i].y());
      if (!frame.contains(p) && !frame.contains(q)) continue;
      const bool automated = i < automated_[a].size() && automated_[a][i];
      // Coloured by who will move there, as the mode's band: the robot (automated) or the
      // surgeon, guided.
      cv::line(image, p, q, band_colour(automated ? Mode::kAutomated : Mode::kHapticGuidance), 2,
               cv::LINE_AA);
    }
    if (s.current[a])
      if (const auto c = to_image(*s.current[a])) {
        cv::circle(image, cv::Point2d(c->x(), c->y()), 7, cv::Scalar(255, 255, 255), 2,
                   cv::LINE_AA);
        cv::circle(image, cv::Point2d(c->x(), c->y()), 3, kArm[a], cv::FILLED, cv::LINE_AA);
      }
  }
  // The mode: a band across the top, its word in the middle.
  const int band = std::max(18, image.rows / 16);
  cv::rectangle(image, cv::Rect(0, 0, image.cols, band), band_colour(s.mode), cv::FILLED);
  const double scale = band / 30.0;
  int base = 0;
  const char* word = s.mode ? mode_label(*s.mode) : kNoArbiterLabel;
  const cv::Size text = cv::getTextSize(word, cv::FONT_HERSHEY_SIMPLEX, scale, 2, &base);
  cv::putText(image, word, cv::Point((image.cols - text.width) / 2, (band + text.height) / 2),
              cv::FONT_HERSHEY_SIMPLEX, scale, cv::Scalar(255, 255, 255), 2, cv::LINE_AA);
  // An alarm of the console's (a helper process died): a red band under the mode, its text
  // made to fit the width.
  if (!s.alarm.empty()) {
    cv::rectangle(image, cv::Rect(0, band, image.cols, band), cv::Scalar(0, 0, 200), cv::FILLED);
    double alarm_scale = scale * 0.7;
    cv::Size size = cv::getTextSize(s.alarm, cv::FONT_HERSHEY_SIMPLEX, alarm_scale, 1, &base);
    if (size.width > image.cols - 10) {
      alarm_scale *= static_cast<double>(image.cols - 10) / size.width;
      size = cv::getTextSize(s.alarm, cv::FONT_HERSHEY_SIMPLEX, alarm_scale, 1, &base);
    }
    cv::putText(image, s.alarm, cv::Point(5, band + (band + size.height) / 2),
                cv::FONT_HERSHEY_SIMPLEX, alarm_scale, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
  }
  // A force bar per arm along the bottom: left from the left edge, right from the right edge.
  const int h = std::max(8, image.rows / 40), half = image.cols / 2 - 20;
  for (int a = 0; a < 2; ++a) {
    const double f =
        std::isfinite(s.force[a]) ? std::clamp(s.force[a] / s.max_force, 0.0, 1.0) : 0.0;
    const int len = static_cast<int>(f * half);
    const int y = image.rows - h - 6;
    const cv::Rect outline =
        a == 0 ? cv::Rect(10, y, half, h) : cv::Rect(image.cols - 10 - half, y, half, h);
    const cv::Rect fill =
        a == 0 ? cv::Rect(10, y, len, h) : cv::Rect(image.cols - 10 - len, y, len, h);
    cv::rectangle(image, fill, kArm[a], cv::FILLED);
    cv::rectangle(image, outline, cv::Scalar(255, 255, 255), 1);
  }
}

}  // namespace hubot::vision
