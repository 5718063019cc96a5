// The simulated stereo endoscope: what a calibrated stereo pair with lens distortion sees of a
// scene of shaded spheres (the coloured markers) over a textured, vignetted tissue background,
// lit from the endoscope's tip (so highlights face the lens), with sensor noise; or a
// chessboard at a given pose, for calibrating in simulation. Every pixel's viewing ray is the
// inverse of the calibration's lens model (cv::undistortPoints), so what is rendered is what
// the calibration predicts; edges are antialiased. Plain C++ over cv::Mat.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <opencv2/core/mat.hpp>
#include <random>
#include <vector>

#include "hubot/vision/calibration.hpp"
#include "hubot/vision/stereo_calibrate.hpp"

namespace hubot::vision {

struct Sphere {
  Eigen::Vector3d centre;       ///< [m], left camera frame
  double radius = 0.003;        ///< [m]
  cv::Vec3b colour{0, 200, 0};  ///< BGR at full light
};

/// The BGR colour a marker of each default id is painted (green, yellow, red, blue).
cv::Vec3b marker_paint(int id);

struct RenderOptions {
  double noise = 2.0;     ///< sensor noise, standard deviation [grey levels]
  double light = 1.0;     ///< light gain this frame (lighting variation: vary it)
  double shininess = 40;  ///< specular exponent of the markers
  double specular = 0.8;  ///< strength of the highlight
};

/// `n` chessboard poses (left camera frame) for calibrating: the board tilted up to ±29° both
/// ways and turned a little, its centre anywhere in the middle half of the view at 70–120 mm.
std::vector<Eigen::Isometry3d> chessboard_views(int n, int cols, int rows, double square,
                                                std::uint64_t seed = 9);

class EndoscopeRenderer {
 public:
  /// `seed` fixes the background texture and the noise sequence.
  EndoscopeRenderer(const StereoCalibration& truth, std::uint64_t seed = 1);

  const StereoCalibration& calibration() const { return c_; }

  /// Renders both images (8-bit BGR, the calibration's size) of the spheres over the background.
  void render(const std::vector<Sphere>& spheres, const RenderOptions& o, cv::Mat& left,
              cv::Mat& right);

  /// Renders a chessboard of `cols`×`rows` inner corners and `square` [m] squares (with a white
  /// margin one square wide) whose first inner corner is at `board`'s origin, its squares along
  /// its x and y axes (left camera frame), over the background.
  void render_chessboard(const Eigen::Isometry3d& board, int cols, int rows, double square,
                         const RenderOptions& o, cv::Mat& left, cv::Mat& right);

 private:
  struct View {
    std::vector<Eigen::Vector2f> ray;  // per pixel: normalised image coordinates (x/z, y/z)
    cv::Mat background;                // CV_32FC3
    Eigen::Matrix3d R;                 // left camera frame → this camera
    Eigen::Vector3d T;
  };
  void noise(const RenderOptions& o, cv::Mat& image);
  Eigen::Vector2f ray_at(const View& v, double x, double y) const;

  StereoCalibration c_;
  View views_[2];
  std::mt19937_64 rng_;
  cv::Mat canvas_, noise_;  // scratch, reused frame after frame
};

/// The renderer's views of a chessboard at chessboard_views(n, ...), named "view1", "view2", ...
std::vector<StereoView> render_chessboard_views(EndoscopeRenderer& r, int n,
                                                const ChessboardOptions& board);

}  // namespace hubot::vision
