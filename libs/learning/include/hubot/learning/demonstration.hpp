// A surgeon's demonstration: 16-D robot data (per arm: position [m], orientation quaternion,
// grasp [rad]) and 12-D vision (4 markers, 3-D [m]) sampled at 50 Hz in the task frame of one
// rig (hubot/core/rig.hpp): each arm's tool is checked against that arm's reach.
#pragma once

#include <Eigen/Core>
#include <array>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "hubot/core/pose.hpp"
#include "hubot/core/rig.hpp"

namespace hubot::learning {

/// Column layout of a demonstration, as in the CSV header (after `t`).
inline constexpr int kRobotDims = 16;
inline constexpr int kVisionDims = 12;
inline constexpr int kArmDims = 8;  // x, y, z, qx, qy, qz, qw, grasp
inline constexpr int kLeft = 0;
inline constexpr int kRight = 1;

/// Where an arm's values sit among its kArmDims columns of a robot row (the left arm's
/// columns first, then the right arm's): position x, y, z; orientation qx, qy, qz, qw; jaw.
struct ArmColumns {
  static constexpr int kPosition = 0;
  static constexpr int kOrientation = 3;
  static constexpr int kQw = 6;
  static constexpr int kGrasp = 7;
};
static_assert(ArmColumns::kGrasp + 1 == kArmDims && 2 * kArmDims == kRobotDims,
              "the 16-D robot row");

/// The first column of `arm` (kLeft or kRight) in a robot row.
constexpr int arm_column(int arm) { return arm * kArmDims; }

/// `arm`'s pose in a robot row — of a demonstration, a path, a regression mean — with its
/// orientation as stored (not normalised).
template <class Row>
ArmPose arm_pose(const Row& row, int arm) {
  const int c = arm_column(arm);
  ArmPose p;
  p.position = Eigen::Vector3d(row(c + ArmColumns::kPosition), row(c + ArmColumns::kPosition + 1),
                               row(c + ArmColumns::kPosition + 2));
  p.orientation = Eigen::Quaterniond(row(c + ArmColumns::kQw), row(c + ArmColumns::kOrientation),
                                     row(c + ArmColumns::kOrientation + 1),
                                     row(c + ArmColumns::kOrientation + 2));
  p.grasp = row(c + ArmColumns::kGrasp);
  return p;
}

/// Writes `arm`'s pose into a robot row.
template <class Row>
void put_arm_pose(Row&& row, int arm, const ArmPose& p) {
  const int c = arm_column(arm);
  for (int j = 0; j < 3; ++j) row(c + ArmColumns::kPosition + j) = p.position(j);
  row(c + ArmColumns::kOrientation) = p.orientation.x();
  row(c + ArmColumns::kOrientation + 1) = p.orientation.y();
  row(c + ArmColumns::kOrientation + 2) = p.orientation.z();
  row(c + ArmColumns::kQw) = p.orientation.w();
  row(c + ArmColumns::kGrasp) = p.grasp;
}
/// Vision markers: 0 left tool, 1 right tool, 2 and 3 the site landmarks.
inline constexpr int kMarkers = 4;

/// Column names of the demonstration CSV, `t` first.
const std::array<std::string_view, 1 + kRobotDims + kVisionDims>& csv_columns();

struct Demonstration {
  std::string name;        ///< where it came from (file name)
  std::string rig;         ///< the rig it was demonstrated on (its task frame); empty: not known
  Eigen::VectorXd t;       ///< time [s], strictly increasing
  Eigen::MatrixXd robot;   ///< rows: samples; columns: l_x..l_grasp, r_x..r_grasp
  Eigen::MatrixXd vision;  ///< rows: samples; columns: lm0_x..lm3_z

  Eigen::Index size() const { return t.size(); }
  /// Tool tip position of `arm` at sample i [m] (robot data).
  Eigen::Vector3d tool(Eigen::Index i, int arm) const {
    return robot.row(i).segment<3>(arm_column(arm) + ArmColumns::kPosition).transpose();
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

/// Reads a demonstration CSV of `rig` (header row with the columns of csv_columns(), in any
/// order; further columns are ignored; before it, write_csv's "# rig: NAME, frame: task" if the
/// file says where it was demonstrated, which must be `rig`). Throws DataError naming file,
/// line and column.
Demonstration read_csv(const std::string& path, const Rig& rig);
/// The whole text of an input of the learning phase: a regular file of at most `max_bytes`;
/// DataError otherwise ("PATH: cannot read the WHAT", "PATH: is not a regular file ...").
std::string read_input(const std::string& path, std::size_t max_bytes, const std::string& what);
/// Parses CSV text; `name` stands for the file in messages.
Demonstration parse_csv(const std::string& text, const std::string& name, const Rig& rig);
/// Writes a demonstration as CSV with the standard header (after its rig's line, if known).
void write_csv(const Demonstration& d, const std::string& path);
std::string to_csv(const Demonstration& d);

/// What a demonstration's samples may be (with the rig's envelope: tools in the workspace, jaws
/// in range): at most this far apart in time [s], quaternions this close to unit norm (then
/// normalised), markers this far from the origin [m].
inline constexpr double kMaxSampleGap = 1.0;
inline constexpr double kQuaternionTolerance = 0.05;
inline constexpr double kMaxMarkerDistance = 2.0;
/// The longest demonstration: two hours at 50 Hz (a task of the rig takes minutes). What a
/// demonstration holds is bounded so, whatever its source says of its times.
inline constexpr std::size_t kMaxDemonstrationSamples = 360000;

/// Checks sizes, finiteness and increasing time; throws DataError naming the sample.
void validate(const Demonstration& d);
/// Checks what a demonstration of the rig can be (the limits above; tools in the rig's
/// workspace, jaws in range); throws DataError naming the sample. Files (parse_csv) and
/// recordings are checked so on load; demonstrations made in memory need not be.
void check_physics(const Demonstration& d, const Rig& rig);

/// Builds a demonstration from a stream of observations, sampled at ticks: the latest robot
/// state and the latest position of each marker. A tick makes a sample only when the robot
/// state is valid, every marker has been seen and everything is finite. The rule of both the
/// learner's in-situ recording and demonstrations read back from recordings.
class DemonstrationBuilder {
 public:
  using RobotRow = Eigen::Matrix<double, kRobotDims, 1>;
  /// The latest robot state (both arms, as in the CSV columns); `valid` false: link lost.
  void robot(const RobotRow& x, bool valid);
  /// Marker `id` (0..3) seen at `p` [m]; other ids are ignored.
  void marker(int id, const Eigen::Vector3d& p);
  bool marker_seen(int id) const {
    return id >= 0 && id < kMarkers && seen_[static_cast<std::size_t>(id)];
  }
  const Eigen::Vector3d& marker_position(int id) const {
    return markers_[static_cast<std::size_t>(id)];
  }
  /// A tick at time t [s]: appends a sample if the rule allows; returns whether it did.
  /// Once it holds kMaxDemonstrationSamples it appends no more, and finish() refuses it.
  bool sample(double t);
  std::size_t samples() const { return rows_.size(); }
  bool full() const { return rows_.size() >= kMaxDemonstrationSamples; }
  /// Forgets the samples (not the latest observations).
  void clear() { rows_.clear(); }
  /// The samples as a demonstration of `rig` named `name`, validated (throws DataError).
  Demonstration finish(const std::string& name, const Rig& rig) const;

 private:
  RobotRow robot_ = RobotRow::Zero();
  bool robot_valid_ = false;
  std::array<Eigen::Vector3d, kMarkers> markers_{};
  std::array<bool, kMarkers> seen_{};
  std::vector<std::array<double, 1 + kRobotDims + kVisionDims>> rows_;
};

}  // namespace hubot::learning
