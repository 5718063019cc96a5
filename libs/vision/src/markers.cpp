#include "hubot/vision/markers.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <opencv2/imgproc.hpp>
#include <set>

#include "hubot/vision/calibration.hpp"

namespace hubot::vision {

std::vector<MarkerColour> default_marker_colours() {
  return {
      {0, "green", {{40, 85, 80, 255, 40, 255}}},
      {1, "yellow", {{20, 34, 100, 255, 60, 255}}},
      {2, "red", {{170, 8, 100, 255, 40, 255}}},
      {3, "blue", {{100, 130, 100, 255, 40, 255}}},
  };
}

void check_marker_colours(const std::vector<MarkerColour>& colours, const std::string& what) {
  if (colours.empty()) throw VisionError(what + ": no marker colour");
  std::set<int> ids;
  for (const auto& c : colours) {
    const std::string me =
        what + ": marker " + std::to_string(c.id) + (c.name.empty() ? "" : " (" + c.name + ")");
    if (c.id < 0 || c.id > 3)
      throw VisionError(me + ": the id must be 0-3 (0 left tool, 1 right tool, 2 and 3 sites)");
    if (!ids.insert(c.id).second) throw VisionError(me + ": the id is given twice");
    if (c.ranges.empty()) throw VisionError(me + ": no HSV range");
    for (const auto& r : c.ranges) {
      const bool in = r.h_min >= 0 && r.h_min <= 179 && r.h_max >= 0 && r.h_max <= 179 &&
                      r.s_min >= 0 && r.s_max <= 255 && r.v_min >= 0 && r.v_max <= 255;
      if (!in) throw VisionError(me + ": an HSV range outside OpenCV's H 0-179, S 0-255, V 0-255");
      if (r.s_min > r.s_max || r.v_min > r.v_max)
        throw VisionError(me + ": an HSV range with a minimum above its maximum");
    }
  }
}

MarkerDetector::MarkerDetector(std::vector<MarkerColour> colours, DetectOptions options)
    : colours_(std::move(colours)), o_(options) {
  check_marker_colours(colours_, "the marker colours");
  if (o_.cell < 2 || o_.cell > 64) throw VisionError("the marker detector's cell must be 2-64 px");
  // One look-up table: each 5-bit-per-channel BGR bucket's centre converted to HSV once.
  cv::Mat bgr(1, 32768, CV_8UC3), hsv;
  for (int k = 0; k < 32768; ++k)
    bgr.at<cv::Vec3b>(0, k) = cv::Vec3b(static_cast<std::uint8_t>(((k >> 10) & 31) * 8 + 4),
                                        static_cast<std::uint8_t>(((k >> 5) & 31) * 8 + 4),
                                        static_cast<std::uint8_t>((k & 31) * 8 + 4));
  cv::cvtColor(bgr, hsv, cv::COLOR_BGR2HSV);
  lut_.assign(32768, 0);
  for (int k = 0; k < 32768; ++k) {
    const cv::Vec3b p = hsv.at<cv::Vec3b>(0, k);
    for (std::size_t c = 0; c < colours_.size(); ++c) {
      const bool hit = std::any_of(colours_[c].ranges.begin(), colours_[c].ranges.end(),
                                   [&](const HsvRange& r) { return r.contains(p[0], p[1], p[2]); });
      if (hit) {
        lut_[static_cast<std::size_t>(k)] = static_cast<std::uint8_t>(c + 1);
        break;
      }
    }
  }
  counts_.resize(colours_.size());
  blobs_.resize(colours_.size());
}

namespace {
/// The span of `label` in a row of labels between x0 and x1 (inclusive): from the first to the
/// last pair of neighbouring pixels of it (a lone noisy pixel neither starts nor ends one).
bool row_span(const std::uint8_t* l, std::uint8_t label, int x0, int x1, int& first, int& last) {
  first = last = -1;
  for (int x = x0; x < x1; ++x)
    if (l[x] == label && l[x + 1] == label) {
      first = x;
      break;
    }
  if (first < 0) return false;
  for (int x = x1; x > first; --x)
    if (l[x] == label && l[x - 1] == label) {
      last = x;
      break;
    }
  return last >= 0;
}
}  // namespace

const std::vector<std::vector<Blob>>& MarkerDetector::detect(const cv::Mat& bgr) {
  if (bgr.type() != CV_8UC3 || bgr.empty())
    throw VisionError("the marker detector takes 8-bit BGR images");
  if (bgr.cols != width_ || bgr.rows != height_) {
    width_ = bgr.cols;
    height_ = bgr.rows;
    cells_x_ = (width_ + o_.cell - 1) / o_.cell;
    cells_y_ = (height_ + o_.cell - 1) / o_.cell;
    labels_.assign(static_cast<std::size_t>(width_) * static_cast<std::size_t>(height_), 0);
    component_.assign(static_cast<std::size_t>(cells_x_ * cells_y_), -1);
  }
  for (auto& c : counts_) c.assign(static_cast<std::size_t>(cells_x_ * cells_y_), 0);
  const std::uint8_t* lut = lut_.data();
  for (int y = 0; y < height_; ++y) {
    const std::uint8_t* p = bgr.ptr<std::uint8_t>(y);
    std::uint8_t* l = labels_row(y);
    const int row_cells = (y / o_.cell) * cells_x_;
    for (int x = 0; x < width_; ++x, p += 3) {
      const std::uint8_t k = lut[((p[0] >> 3) << 10) | ((p[1] >> 3) << 5) | (p[2] >> 3)];
      l[x] = k;
      if (k) ++counts_[k - 1u][static_cast<std::size_t>(row_cells + x / o_.cell)];
    }
  }
  for (int c = 0; c < static_cast<int>(colours_.size()); ++c) blobs_of(c, bgr);
  return blobs_;
}

void MarkerDetector::blobs_of(int colour, const cv::Mat& bgr) {
  auto& out = blobs_[static_cast<std::size_t>(colour)];
  out.clear();
  const auto& counts = counts_[static_cast<std::size_t>(colour)];
  std::fill(component_.begin(), component_.end(), -1);
  struct Component {
    int x0, y0, x1, y1;
    int pixels;
  };
  std::vector<Component> comps;
  for (int start = 0; start < cells_x_ * cells_y_; ++start) {
    if (counts[static_cast<std::size_t>(start)] < o_.cell_pixels ||
        component_[static_cast<std::size_t>(start)] >= 0)
      continue;
    Component k{start % cells_x_, start / cells_x_, start % cells_x_, start / cells_x_, 0};
    const int n = static_cast<int>(comps.size());
    stack_.clear();
    stack_.push_back(start);
    component_[static_cast<std::size_t>(start)] = n;
    while (!stack_.empty()) {
      const int cell = stack_.back();
      stack_.pop_back();
      const int cx = cell % cells_x_, cy = cell / cells_x_;
      k.pixels += counts[static_cast<std::size_t>(cell)];
      k.x0 = std::min(k.x0, cx), k.x1 = std::max(k.x1, cx), k.y0 = std::min(k.y0, cy),
      k.y1 = std::max(k.y1, cy);
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const int nx = cx + dx, ny = cy + dy;
          if (nx < 0 || ny < 0 || nx >= cells_x_ || ny >= cells_y_) continue;
          const int q = ny * cells_x_ + nx;
          if (counts[static_cast<std::size_t>(q)] < o_.cell_pixels ||
              component_[static_cast<std::size_t>(q)] >= 0)
            continue;
          component_[static_cast<std::size_t>(q)] = n;
          stack_.push_back(q);
        }
    }
    comps.push_back(k);
  }
  std::sort(comps.begin(), comps.end(),
            [](const Component& a, const Component& b) { return a.pixels > b.pixels; });
  const auto label = static_cast<std::uint8_t>(colour + 1);
  for (const Component& k : comps) {
    if (static_cast<int>(out.size()) >= o_.max_candidates || k.pixels < o_.min_area / 2) break;
    // The blob's pixels: the row spans of its colour over its cells and one cell around them.
    // A span starts and ends on two neighbouring pixels of the colour (a lone noisy pixel
    // neither starts nor ends one); what lies between — a highlight — is filled.
    const int x0 = std::max(0, (k.x0 - 1) * o_.cell),
              x1 = std::min(width_ - 1, (k.x1 + 2) * o_.cell - 1);
    const int y0 = std::max(0, (k.y0 - 1) * o_.cell),
              y1 = std::min(height_ - 1, (k.y1 + 2) * o_.cell - 1);
    double area = 0, sx = 0, sy = 0;
    int min_x = width_, max_x = -1, min_y = height_, max_y = -1;
    for (int y = y0; y <= y1; ++y) {
      const std::uint8_t* l = labels_row(y);
      int first = 0, last = 0;
      if (!row_span(l, label, x0, x1, first, last)) continue;
      const double len = last - first + 1;
      area += len;
      sx += 0.5 * (first + last) * len;
      sy += y * len;
      min_x = std::min(min_x, first), max_x = std::max(max_x, last), min_y = std::min(min_y, y),
      max_y = std::max(max_y, y);
    }
    if (area < o_.min_area) continue;
    Blob b;
    b.centre = {sx / area, sy / area};
    b.area = area;
    b.radius = 0.5 * std::max(max_x - min_x + 1, max_y - min_y + 1);
    b.roundness = std::min(1.0, area / (std::numbers::pi * b.radius * b.radius));
    refine(label, bgr, min_x, max_x, min_y, max_y, b);
    out.push_back(b);
  }
}

namespace {
/// Saturation, (max - min) / max, of a BGR pixel: the same on the lit and the shaded side.
inline float saturation(const std::uint8_t* p) {
  const int hi = std::max({p[0], p[1], p[2]}), lo = std::min({p[0], p[1], p[2]});
  return hi > 0 ? static_cast<float>(hi - lo) / static_cast<float>(hi) : 0.0f;
}

float median(std::vector<float>& v) {
  if (v.empty()) return 0;
  std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
  return v[v.size() / 2];
}
}  // namespace

void MarkerDetector::refine(std::uint8_t label, const cv::Mat& bgr, int min_x, int max_x, int min_y,
                            int max_y, Blob& b) {
  // The blob's filled mask, and around it: its inner part (weight 1), the band across its
  // edge, and a ring of background outside. Each band pixel weighs the part of it the marker
  // covers, read from its saturation between the background's and the marker's: sub-pixel edges.
  const int m = 3;
  const cv::Rect box =
      cv::Rect(min_x - m, min_y - m, max_x - min_x + 1 + 2 * m, max_y - min_y + 1 + 2 * m) &
      cv::Rect(0, 0, width_, height_);
  filled_.create(box.size(), CV_8U);
  filled_.setTo(0);
  for (int y = box.y; y < box.y + box.height; ++y) {
    const std::uint8_t* l = labels_row(y);
    int first = 0, last = 0;
    if (!row_span(l, label, box.x, box.x + box.width - 1, first, last)) continue;
    std::uint8_t* f = filled_.ptr<std::uint8_t>(y - box.y);
    for (int x = first; x <= last; ++x) f[x - box.x] = 1;
  }
  const cv::Mat k = cv::getStructuringElement(cv::MORPH_RECT, cv::Size(3, 3));
  cv::erode(filled_, inner_, k);
  cv::dilate(filled_, outer_, k);
  cv::dilate(outer_, ring_, k, cv::Point(-1, -1), 2);
  std::vector<float> in, bg;
  for (int y = 0; y < box.height; ++y) {
    const std::uint8_t* p = bgr.ptr<std::uint8_t>(y + box.y) + 3 * box.x;
    const std::uint8_t* l = labels_row(y + box.y) + box.x;
    for (int x = 0; x < box.width; ++x) {
      if (inner_.at<std::uint8_t>(y, x) && l[x] == label)
        in.push_back(saturation(p + 3 * x));
      else if (ring_.at<std::uint8_t>(y, x) && !outer_.at<std::uint8_t>(y, x))
        bg.push_back(saturation(p + 3 * x));
    }
  }
  const float s_in = median(in), s_bg = median(bg);
  if (!(s_in - s_bg > 0.15f))
    return;  // too little contrast to weigh the edge: the filled spans stand
  double w_sum = 0, sx = 0, sy = 0;
  for (int y = 0; y < box.height; ++y) {
    const std::uint8_t* p = bgr.ptr<std::uint8_t>(y + box.y) + 3 * box.x;
    const std::uint8_t* l = labels_row(y + box.y) + box.x;
    for (int x = 0; x < box.width; ++x) {
      double w = 0;
      if (inner_.at<std::uint8_t>(y, x))
        w = 1;
      else if (outer_.at<std::uint8_t>(y, x) &&
               (l[x] == 0 || l[x] == label))  // not another marker's
        w = std::clamp((saturation(p + 3 * x) - s_bg) / (s_in - s_bg), 0.0f, 1.0f);
      w_sum += w;
      sx += w * (x + box.x);
      sy += w * (y + box.y);
    }
  }
  if (w_sum < o_.min_area / 2) return;
  b.centre = {sx / w_sum, sy / w_sum};
  if (b.roundness < 0.9) fit_visible_edge(label, box, b);
}

void MarkerDetector::fit_visible_edge(std::uint8_t label, const cv::Rect& box, Blob& b) {
  // A marker partly hidden by another (or cut by the image's edge): the centre of its visible
  // part is not its centre. Its outline where it meets the background is still the sphere's:
  // a circle fitted to that part of the outline (least squares, Kåsa) gives the centre.
  double sx = 0, sy = 0, sxx = 0, syy = 0, sxy = 0, sxz = 0, syz = 0, sz = 0;
  int n = 0, hidden_edge = 0;
  for (int y = 0; y < box.height; ++y)
    for (int x = 0; x < box.width; ++x) {
      if (!filled_.at<std::uint8_t>(y, x)) continue;
      const int gx = x + box.x, gy = y + box.y;
      bool edge = false, hidden = false;
      const int dx[4] = {1, -1, 0, 0}, dy[4] = {0, 0, 1, -1};
      for (int k = 0; k < 4 && !hidden; ++k) {
        const int qx = gx + dx[k], qy = gy + dy[k];
        if (qx < 0 || qy < 0 || qx >= width_ || qy >= height_) {
          hidden = true;  // the image ends here
          continue;
        }
        const int lx = x + dx[k], ly = y + dy[k];
        const bool inside = lx >= 0 && ly >= 0 && lx < box.width && ly < box.height &&
                            filled_.at<std::uint8_t>(ly, lx);
        if (inside) continue;
        edge = true;
      }
      // Another marker within 2 px: in front of it (mixed colours between them are neither's).
      if (edge)
        for (int qy = std::max(0, gy - 2); qy <= std::min(height_ - 1, gy + 2) && !hidden; ++qy)
          for (int qx = std::max(0, gx - 2); qx <= std::min(width_ - 1, gx + 2); ++qx) {
            const std::uint8_t other =
                labels_[static_cast<std::size_t>(qy) * static_cast<std::size_t>(width_) +
                        static_cast<std::size_t>(qx)];
            if (other != 0 && other != label) {
              hidden = true;
              break;
            }
          }
      if (hidden) ++hidden_edge;
      if (!edge || hidden) continue;
      const double X = gx, Y = gy, Z = X * X + Y * Y;
      sx += X, sy += Y, sxx += X * X, syy += Y * Y, sxy += X * Y, sxz += X * Z, syz += Y * Z,
          sz += Z;
      ++n;
    }
  b.visible_edge = n + hidden_edge > 0 ? static_cast<double>(n) / (n + hidden_edge) : 0.0;
  // Nothing in front of it (a small marker is simply not round on the pixel grid): the
  // weighted centre stands.
  if (n < 12 || hidden_edge * 10 < n + hidden_edge) return;
  // x² + y² + D x + E y + F = 0, least squares: the normal equations.
  Eigen::Matrix3d A;
  A << sxx, sxy, sx, sxy, syy, sy, sx, sy, n;
  const Eigen::Vector3d rhs(-sxz, -syz, -sz);
  const Eigen::Vector3d def = A.colPivHouseholderQr().solve(rhs);
  const Eigen::Vector2d centre(-def(0) / 2, -def(1) / 2);
  const double r2 = centre.squaredNorm() - def(2);
  if (!centre.allFinite() || !(r2 > 0)) return;
  const double r = std::sqrt(r2);
  // A fit that does not describe the blob (too few, too straight an arc) is not used.
  if (r < 0.6 * b.radius || r > 1.6 * b.radius || (centre - b.centre).norm() > b.radius) return;
  b.centre = centre;
}

}  // namespace hubot::vision
