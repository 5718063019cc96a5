// A surgeon's demonstration: 16-D robot data (per arm: position [m], orientation quaternion,
// grasp [rad]) and 12-D vision (4 markers, 3-D [m]) sampled at 50 Hz in one robot frame.
#pragma once

#include <array>
#include <stdexcept>
#include <string>
#include <string_view>

#include <Eigen/Core>

namespace hubot::learning {

/// Column layout of a demonstration, as in the CSV header (after `t`).
inline constexpr int kRobotDims = 16;
inline constexpr int kVisionDims = 12;
inline constexpr int kArmDims = 8;  // x, y, z, qx, qy, qz, qw, grasp
inline constexpr int kLeft = 0;
inline constexpr int kRight = 1;
/// Vision markers: 0 left tool, 1 right tool, 2 and 3 the site landmarks.
inline constexpr int kMarkers = 4;

/// Column names of the demonstration CSV, `t` first.
const std::array<std::string_view, 1 + kRobotDims + kVisionDims>& csv_columns();

struct Demonstration {
  std::string name;       ///< where it came from (file name)
  Eigen::VectorXd t;      ///< time [s], strictly increasing
  Eigen::MatrixXd robot;  ///< rows: samples; columns: l_x..l_grasp, r_x..r_grasp
  Eigen::MatrixXd vision; ///< rows: samples; columns: lm0_x..lm3_z

  Eigen::Index size() const { return t.size(); }
  /// Tool tip position of `arm` at sample i [m] (robot data).
  Eigen::Vector3d tool(Eigen::Index i, int arm) const {
    return robot.row(i).segment<3>(arm * kArmDims).transpose();
  }
  /// Marker m at sample i [m] (vision data).
  Eigen::Vector3d marker(Eigen::Index i, int m) const {
    return vision.row(i).segment<3>(m * 3).transpose();
  }
};

/// Bad demonstration data; the message names the file and, where known, line and column.
class DataError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Minimum number of samples of a usable demonstration.
inline constexpr Eigen::Index kMinSamples = 10;

/// Reads a demonstration CSV (header row with the columns of csv_columns(), in any order;
/// further columns are ignored). Throws DataError naming file, line and column.
Demonstration read_csv(const std::string& path);
/// Parses CSV text; `name` stands for the file in messages.
Demonstration parse_csv(const std::string& text, const std::string& name);
/// Writes a demonstration as CSV with the standard header.
void write_csv(const Demonstration& d, const std::string& path);
std::string to_csv(const Demonstration& d);

/// Checks sizes, finiteness and increasing time; throws DataError naming the sample.
void validate(const Demonstration& d);

}  // namespace hubot::learning
