#include "hubot/vision/render.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#include <opencv2/imgproc.hpp>

namespace hubot::vision {

cv::Vec3b marker_paint(int id) {
  switch (id) {
    case 0:
      return {40, 190, 30};  // green
    case 1:
      return {20, 200, 215};  // yellow
    case 2:
      return {35, 30, 200};  // red
    case 3:
      return {200, 70, 20};  // blue
    default:
      return {200, 200, 200};
  }
}

std::vector<Eigen::Isometry3d> chessboard_views(int n, int cols, int rows, double square,
                                                std::uint64_t seed) {
  std::vector<Eigen::Isometry3d> poses;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> tilt(-0.5, 0.5), depth(0.06, 0.12), shift(-0.45, 0.45);
  for (int i = 0; i < n; ++i) {
    Eigen::Isometry3d p = Eigen::Isometry3d::Identity();
    p.linear() = (Eigen::AngleAxisd(tilt(rng), Eigen::Vector3d::UnitX()) *
                  Eigen::AngleAxisd(tilt(rng), Eigen::Vector3d::UnitY()) *
                  Eigen::AngleAxisd(0.3 * tilt(rng), Eigen::Vector3d::UnitZ()))
                     .toRotationMatrix();
    const double z = depth(rng);
    const Eigen::Vector3d centre(shift(rng) * z, shift(rng) * z, z);
    p.translation() =
        centre - p.linear() * Eigen::Vector3d((cols - 1) * square / 2, (rows - 1) * square / 2, 0);
    poses.push_back(p);
  }
  return poses;
}

EndoscopeRenderer::EndoscopeRenderer(const StereoCalibration& truth, std::uint64_t seed)
    : c_(truth), rng_(seed) {
  check_stereo_calibration(c_, "the simulated endoscope's calibration");
  const int w = c_.width, h = c_.height;
  std::vector<cv::Point2d> pixels;
  pixels.reserve(static_cast<std::size_t>(w * h));
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) pixels.emplace_back(x, y);
  const Camera* cams[2] = {&c_.left, &c_.right};
  cv::RNG texture_rng(seed * 7919 + 17);
  for (int s = 0; s < 2; ++s) {
    View& v = views_[s];
    cv::Mat K, D;
    cv::eigen2cv(cams[s]->K, K);
    Eigen::RowVectorXd d = cams[s]->D.transpose();
    cv::eigen2cv(d, D);
    std::vector<cv::Point2d> rays;
    cv::undistortPoints(
        pixels, rays, K, D, cv::noArray(), cv::noArray(),
        cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 30, 1e-10));
    v.ray.resize(rays.size());
    for (std::size_t i = 0; i < rays.size(); ++i)
      v.ray[i] = {static_cast<float>(rays[i].x), static_cast<float>(rays[i].y)};
    v.R = s == 0 ? Eigen::Matrix3d::Identity() : c_.R;
    v.T = s == 0 ? Eigen::Vector3d::Zero() : c_.T;
    // Tissue: a pale pink with blotches and fine grain, darker toward the corners (vignetting).
    cv::Mat coarse(h, w, CV_32F), fine(h, w, CV_32F);
    texture_rng.fill(coarse, cv::RNG::NORMAL, 0, 1);
    texture_rng.fill(fine, cv::RNG::NORMAL, 0, 1);
    cv::GaussianBlur(coarse, coarse, cv::Size(0, 0), 12);
    cv::GaussianBlur(fine, fine, cv::Size(0, 0), 1.2);
    cv::normalize(coarse, coarse, -1, 1, cv::NORM_MINMAX);
    cv::normalize(fine, fine, -1, 1, cv::NORM_MINMAX);
    v.background.create(h, w, CV_32FC3);
    const double base[3] = {118, 124, 158};
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const double rx = (x - w / 2.0) / (w / 2.0), ry = (y - h / 2.0) / (w / 2.0);
        const double vignette = 1.0 - 0.35 * (rx * rx + ry * ry);
        const double t = 22 * coarse.at<float>(y, x) + 8 * fine.at<float>(y, x);
        cv::Vec3f& p = v.background.at<cv::Vec3f>(y, x);
        for (int k = 0; k < 3; ++k)
          p[k] = static_cast<float>((base[k] + t * (k == 2 ? 1.1 : 0.9)) * vignette);
      }
  }
}

Eigen::Vector2f EndoscopeRenderer::ray_at(const View& v, double x, double y) const {
  const int w = c_.width, h = c_.height;
  x = std::clamp(x, 0.0, w - 1.001);
  y = std::clamp(y, 0.0, h - 1.001);
  const int x0 = static_cast<int>(x), y0 = static_cast<int>(y);
  const float fx = static_cast<float>(x - x0), fy = static_cast<float>(y - y0);
  const auto at = [&](int xx, int yy) { return v.ray[static_cast<std::size_t>(yy * w + xx)]; };
  return (1 - fy) * ((1 - fx) * at(x0, y0) + fx * at(x0 + 1, y0)) +
         fy * ((1 - fx) * at(x0, y0 + 1) + fx * at(x0 + 1, y0 + 1));
}

namespace {
constexpr double kSub[4][2] = {{-0.25, -0.25}, {0.25, -0.25}, {-0.25, 0.25}, {0.25, 0.25}};

/// The raw pixel of a point of a view's frame (lens distortion included).
cv::Point2d project_raw(const Camera& cam, const Eigen::Vector3d& p) {
  cv::Mat K, D;
  cv::eigen2cv(cam.K, K);
  Eigen::RowVectorXd d = cam.D.transpose();
  cv::eigen2cv(d, D);
  std::vector<cv::Point3d> in{{p.x(), p.y(), p.z()}};
  std::vector<cv::Point2d> out;
  const cv::Mat zero = cv::Mat::zeros(3, 1, CV_64F);
  cv::projectPoints(in, zero, zero, K, D, out);
  return out[0];
}
}  // namespace

void EndoscopeRenderer::noise(const RenderOptions& o, cv::Mat& image) {
  if (o.noise <= 0) return;
  noise_.create(image.size(), CV_16SC3);  // made once, refilled each frame
  cv::RNG r(rng_());
  r.fill(noise_, cv::RNG::NORMAL, 0, o.noise);
  cv::add(image, noise_, image, cv::noArray(), CV_8U);
}

void EndoscopeRenderer::render(const std::vector<Sphere>& spheres, const RenderOptions& o,
                               cv::Mat& left, cv::Mat& right) {
  cv::Mat* out[2] = {&left, &right};
  const Camera* cams[2] = {&c_.left, &c_.right};
  const int w = c_.width, h = c_.height;
  for (int s = 0; s < 2; ++s) {
    const View& v = views_[s];
    v.background.convertTo(canvas_, CV_32FC3, o.light);
    // Far to near: a nearer sphere is painted over a farther one (occlusion).
    std::vector<std::pair<double, const Sphere*>> order;
    for (const Sphere& sp : spheres) order.emplace_back((v.R * sp.centre + v.T).norm(), &sp);
    std::sort(order.begin(), order.end(),
              [](const auto& a, const auto& b) { return a.first > b.first; });
    for (const auto& [dist, sp] : order) {
      const Eigen::Vector3d c = v.R * sp->centre + v.T;
      const double r = sp->radius;
      if (!(c.z() > r + 1e-4) || !c.allFinite()) continue;  // behind the lens, or touching it
      const cv::Point2d centre = project_raw(*cams[s], c);
      const double r_px = cams[s]->K(0, 0) * r / (c.z() - r) * 1.4 + 3;
      const int x0 = std::max(0, static_cast<int>(centre.x - r_px)),
                x1 = std::min(w - 1, static_cast<int>(centre.x + r_px) + 1);
      const int y0 = std::max(0, static_cast<int>(centre.y - r_px)),
                y1 = std::min(h - 1, static_cast<int>(centre.y + r_px) + 1);
      const double cc = c.squaredNorm() - r * r;
      for (int y = y0; y <= y1; ++y)
        for (int x = x0; x <= x1; ++x) {
          double acc[3] = {0, 0, 0};
          int hits = 0;
          for (const auto& sub : kSub) {
            const Eigen::Vector2f q = ray_at(v, x + sub[0], y + sub[1]);
            const Eigen::Vector3d d(q.x(), q.y(), 1.0);
            const double a = d.squaredNorm(), b = d.dot(c), disc = b * b - a * cc;
            if (disc < 0) continue;
            const double t = (b - std::sqrt(disc)) / a;
            const Eigen::Vector3d p = t * d;
            const Eigen::Vector3d n = (p - c) / r;
            const double lambert = std::max(0.0, n.dot(-p.normalized()));  // lit from the lens
            const double falloff = std::clamp(std::pow(0.09 / p.norm(), 0.8), 0.4, 1.6);
            const double spec = o.specular * std::pow(lambert, o.shininess);
            for (int k = 0; k < 3; ++k)
              acc[k] += o.light * (falloff * sp->colour[k] * (0.25 + 0.75 * lambert) + 255 * spec);
            ++hits;
          }
          if (!hits) continue;
          const float cover = static_cast<float>(hits) / 4.0f;
          cv::Vec3f& px = canvas_.at<cv::Vec3f>(y, x);
          for (int k = 0; k < 3; ++k)
            px[k] = (1 - cover) * px[k] + cover * static_cast<float>(acc[k] / hits);
        }
    }
    canvas_.convertTo(*out[s], CV_8UC3);
    noise(o, *out[s]);
  }
}

void EndoscopeRenderer::render_chessboard(const Eigen::Isometry3d& board, int cols, int rows,
                                          double square, const RenderOptions& o, cv::Mat& left,
                                          cv::Mat& right) {
  cv::Mat* out[2] = {&left, &right};
  const int w = c_.width, h = c_.height;
  for (int s = 0; s < 2; ++s) {
    const View& v = views_[s];
    v.background.convertTo(canvas_, CV_32FC3, o.light);
    const Eigen::Vector3d origin = v.R * board.translation() + v.T;
    const Eigen::Matrix3d axes = v.R * board.linear();
    const Eigen::Vector3d ex = axes.col(0), ey = axes.col(1), n = axes.col(2);
    const double on = n.dot(origin);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        float acc = 0;
        int hits = 0;
        for (const auto& sub : kSub) {
          const Eigen::Vector2f q = ray_at(v, x + sub[0], y + sub[1]);
          const Eigen::Vector3d d(q.x(), q.y(), 1.0);
          const double nd = n.dot(d);
          if (std::abs(nd) < 1e-9) continue;
          const double t = on / nd;
          if (t <= 0) continue;
          const Eigen::Vector3d rel = t * d - origin;
          const double u = ex.dot(rel) / square, vv = ey.dot(rel) / square;
          if (u < -2 || vv < -2 || u >= cols + 1 || vv >= rows + 1)
            continue;  // off the board (margin included)
          const int iu = static_cast<int>(std::floor(u)), iv = static_cast<int>(std::floor(vv));
          const bool inside = iu >= -1 && iv >= -1 && iu < cols && iv < rows;
          const bool black = inside && ((iu + iv) & 1) == 0;
          acc += black ? 25.0f : 225.0f;
          ++hits;
        }
        if (!hits) continue;
        const float cover = static_cast<float>(hits) / 4.0f,
                    value = static_cast<float>(o.light) * acc / static_cast<float>(hits);
        cv::Vec3f& px = canvas_.at<cv::Vec3f>(y, x);
        for (int k = 0; k < 3; ++k) px[k] = (1 - cover) * px[k] + cover * value;
      }
    canvas_.convertTo(*out[s], CV_8UC3);
    noise(o, *out[s]);
  }
}

std::vector<StereoView> render_chessboard_views(EndoscopeRenderer& r, int n,
                                                const ChessboardOptions& board) {
  std::vector<StereoView> views;
  int i = 0;
  for (const auto& pose : chessboard_views(n, board.cols, board.rows, board.square)) {
    StereoView v{"view" + std::to_string(++i), {}, {}};
    r.render_chessboard(pose, board.cols, board.rows, board.square, {}, v.left, v.right);
    views.push_back(std::move(v));
  }
  return views;
}

}  // namespace hubot::vision
