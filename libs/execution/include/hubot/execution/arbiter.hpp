// The arbiter's cycle as plain C++/Eigen (no DDS): from the latest robot state, master
// state, pedals and guiding path to the mode and the robot command of this millisecond.
// Manual modes send the surgeon's motion as increments (teleoperation); AUTOMATED sends
// absolute targets along the path in its own time from where the task is, blending from where
// the robot is onto the path as it goes (no jump, never backward), to the end of the segment.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "hubot/core/rig.hpp"
#include "hubot/execution/guidance.hpp"
#include "hubot/execution/modes.hpp"
#include "hubot/execution/progress.hpp"
#include "hubot/execution/teleop.hpp"

namespace hubot::execution {

/// How the arbiter finds where the task is (docs/execution.md, "Task progress").
enum class ProgressEstimate {
  kWindowed,  ///< TaskProgress: the paper's windowed search per arm
  kForward,   ///< ForwardProgress: the forward algorithm over the CHMM states (with a model; else
              ///< windowed)
};

struct ArbiterOptions {
  ProgressEstimate estimate = ProgressEstimate::kForward;  ///< with CHMM states; else windowed
  ProgressOptions progress;         ///< the per-arm windowed search (task progress)
  ForwardOptions forward;           ///< the forward algorithm's
  double scale = 0.3;               ///< robot motion per master motion
  std::array<ArmFrames, 2> frames;  ///< per arm, ITP → task frame
  double stale_s = 0.02;            ///< robot or master state older than this: stale
  double safety_m = 0.02;  ///< no automated start with a tool this close to the other or a site
  /// Entering AUTOMATED the robot follows the path at once, and where it is off the path the
  /// offset fades at these rates, position, rotation and jaw together (the slowest sets the
  /// time); a replay's approach onto its first pose moves at them.
  double approach_speed = 0.02;    ///< [m/s]
  double approach_rotation = 0.5;  ///< [rad/s]
  double approach_grasp = 0.5;     ///< [rad/s]
  /// Beyond the paper: automated surgemes run this many times faster than the demonstrations
  /// (≥ 1), never faster than the envelope's tool speed allows along the path. 1: as demonstrated.
  double automated_speed = 1.0;
  double max_recording_s = 300;  ///< an in-situ recording stops by itself after this long
  /// A site seen once and then not for this long [s]: fully manual (the path is anchored on a
  /// site no longer seen). Long enough for a tool resting on a site, hiding it from the camera;
  /// 0: never.
  double site_timeout_s = 3.0;
  /// Landmarks heard, then none at all for this long [s] (vision or its host gone, its camera
  /// stopped): fully manual at once, so that automated motion never goes on anchored on sites
  /// no longer watched. Far below site_timeout_s: a hidden marker still comes in every
  /// landmarks message (lost), a dead vision sends none. 0: never.
  double landmarks_timeout_s = 0.5;
  /// Pedals heard, then not for this long [s] (their device unplugged, their process gone):
  /// fully manual until they are heard again. The pedals component repeats its state at a
  /// steady rate for it; 0: never (a console whose pedals speak only on change).
  double pedals_timeout_s = 0;
  Rig rig = default_rig();  ///< each arm's reach: states, paths and targets outside it are refused
};

/// Inputs the arbiter refused as implausible (finite, but outside the rig's envelope).
struct Refusals {
  std::uint64_t robot = 0;    ///< robot states: a tool outside the workspace, a jaw out of range
  std::uint64_t masters = 0;  ///< master states: a stylus outside the master's reach
  std::uint64_t targets = 0;  ///< commands it would have sent outside the workspace (held instead)
};

/// In-situ recording and replay of the surgeon's motion, in FULLY_MANUAL.
enum class Request { kRecordStart, kRecordStop, kReplay, kReplayStop };

/// What the arbiter wants the robot to do this cycle.
struct ArbiterCommand {
  enum class Kind { kHold, kIncrement, kAbsolute } kind = Kind::kHold;
  std::array<std::optional<ArmStep>, 2> steps;    ///< kIncrement: per arm (nullopt: hold it)
  std::array<std::optional<ArmPose>, 2> targets;  ///< kAbsolute: per arm
};

class Arbiter {
 public:
  explicit Arbiter(const ArbiterOptions& options = {});

  /// Throws std::invalid_argument naming the point if a guiding path (both arms, same length)
  /// is not finite, leaves the envelope, goes back in time within a surgeme, or jumps more
  /// than the envelope's path step. Reads only the options: callable from any thread.
  void check_path(const std::array<ArmPath, 2>& path) const;
  /// A new guiding path, checked (check_path); the search starts again at its beginning.
  void set_path(const std::array<ArmPath, 2>& path);
  /// The control loop's way: a path already checked with check_path() is swapped in, and
  /// `path` gets the old one (to be freed off the loop). Neither allocates nor throws.
  void adopt_path(std::array<ArmPath, 2>& path) noexcept;
  bool has_path() const { return !path_[0].empty(); }
  /// Checks a progress model against a path of `points` points and prepares it
  /// (prepare_progress_model); throws std::invalid_argument naming the state. Reads only the
  /// options: callable from any thread.
  void prepare_progress(ProgressModel& model, std::size_t points) const;
  /// The control loop's way, right after adopt_path: the path's CHMM states, prepared, swapped
  /// in (`model` gets the old ones; an empty model: none). With ProgressEstimate::kForward and
  /// states the forward algorithm finds where the task is; else the windowed search.
  void adopt_progress_model(ProgressModel& model) noexcept;
  /// Which estimator finds where the task is now.
  ProgressEstimate estimate() const {
    return use_forward_ ? ProgressEstimate::kForward : ProgressEstimate::kWindowed;
  }
  /// The task sites (landmarks 2 and 3, task frame) seen by vision, and when each was last
  /// seen [s]: a site seen once and then not for site_timeout_s makes the mode fully manual
  /// (collaborate again once it is back).
  struct Sites {
    std::array<std::optional<Eigen::Vector3d>, 2> place;
    std::array<double, 2> seen_s{0, 0};
    double heard_s = -1;  ///< when the last landmarks message was taken (< 0: never)
  };
  void set_sites(const Sites& sites) noexcept;
  /// The sites the path is anchored on (the model's, or the learner's): the safety distance is
  /// measured to them wherever vision has not seen a site, so with no camera (a fixed board)
  /// the tool–site check is still active. A site outside the workspace is not taken.
  void set_path_sites(const std::array<Eigen::Vector3d, 2>& sites) noexcept;

  /// A robot state. `valid: false` or non-finite: fully manual at once, the robot held. Finite
  /// but outside the envelope: refused and counted, and with no
  /// state taken for `stale_s` the mode falls back to fully manual, the robot held. True if taken.
  bool robot(const std::array<ArmPose, 2>& arms, bool valid, double time_s);
  /// A master state; outside the masters' reach it is refused like a robot state. True if taken.
  /// `why`: what is wrong with an invalid one ("left master: not calibrated ..."), the reason
  /// the surgeon is shown while it holds the robot; it must outlive the state (a constant).
  bool masters(const std::array<MasterReading, 2>& styluses, bool valid, double time_s,
               std::string_view why = {});
  /// A site landmark (task frame) a tool can reach: inside either arm's workspace.
  bool plausible_site(const Eigen::Vector3d& p) const;
  const Refusals& refusals() const { return refusals_; }
  /// The pedals, heard at `time_s`.
  void pedals(bool takeover, bool collaborate, bool step_back, double time_s = 0);
  /// Something outside the states is wrong (a second writer of the robot's commands): fully
  /// manual with `why` as the reason while it is set; empty clears it.
  void alarm(std::string why) { alarm_ = std::move(why); }
  /// Points searched ahead on the path (w, pauses not counted) from the next cycle on.
  void set_search_window(std::size_t window) {
    o_.progress.window = window;
    windowed_.set_window(window);
  }

  /// One cycle at `now_s`.
  ArbiterCommand cycle(double now_s) noexcept;

  /// A recording or replay request; refused (false, `why` says so) outside FULLY_MANUAL, or to
  /// replay with nothing recorded or a robot that is not fresh.
  bool request(Request r, double now_s, std::string_view& why);
  bool recording() const { return recording_on_; }
  bool replaying() const { return replaying_; }
  /// Samples in the recording (1 per cycle).
  std::size_t recorded() const { return recording_.size(); }

  Mode mode() const { return machine_.mode(); }
  const std::string& reason() const { return machine_.reason(); }
  /// Each arm's progress along its path (in AUTOMATED: the point it is driven along), and per
  /// arm the point it is guided to or driven along.
  std::size_t index(int arm) const;
  /// Where the task is (TaskProgress::task()).
  std::size_t task_index() const { return progress().task(); }
  const PathPoint* guide_point(int arm) const;
  const ArmPath& path(int arm) const { return path_[static_cast<std::size_t>(arm)]; }

 private:
  bool robot_ok(double now_s) const;
  bool masters_ok(double now_s) const;
  bool tool_near() const;
  /// The reason for a site lost too long, or empty.
  std::string_view site_lost(double now_s) const;
  /// Last index of the automated segment that holds `i`.
  std::size_t segment_last(std::size_t i) const;
  void start_automated(double now_s);
  ArbiterCommand automated(double now_s);
  void step_back();
  ArbiterCommand replay(double now_s);
  /// One step of `approach_` toward `goals` at the approach speeds, into `c`; true once both
  /// arrive.
  bool approach(const std::array<ArmPose, 2>& goals, double dt, ArbiterCommand& c);

  ArbiterOptions o_;
  std::array<ArmPath, 2> path_;
  Sites sites_;
  TaskProgress windowed_;
  ForwardProgress forward_;
  bool use_forward_ = false;
  ProgressEstimator& progress() {
    return use_forward_ ? static_cast<ProgressEstimator&>(forward_) : windowed_;
  }
  const ProgressEstimator& progress() const {
    return use_forward_ ? static_cast<const ProgressEstimator&>(forward_) : windowed_;
  }
  std::array<std::optional<Eigen::Vector3d>, 2> path_sites_;
  double automated_rate_ = 1.0;  ///< path time per second in AUTOMATED (automated_speed, capped)
  ModeMachine machine_;
  std::array<Teleoperation, 2> teleop_;
  std::array<ArmPose, 2> robot_;
  bool robot_valid_ = false;
  double robot_time_ = -1;
  std::array<MasterReading, 2> styluses_;
  bool masters_valid_ = false;
  std::string_view masters_why_;
  double masters_time_ = -1;
  bool takeover_ = false, collaborate_ = false, step_back_ = false;
  std::string alarm_;
  std::array<std::string, 2> site_lost_reason_;  // made once: the cycle does not allocate
  std::string landmarks_lost_reason_;
  std::string pedals_lost_reason_;
  double pedals_time_ = -1;
  std::string_view pedals_lost(double now_s) const;
  Refusals refusals_;
  /// Arm `arm`'s tool can be there (task frame), its jaw so open.
  bool inside(std::size_t arm, const ArmPose& p) const;
  bool collaborate_was_ = false, step_back_was_ = false;
  // AUTOMATED: along the path from where the task is, in path time, with each arm's offset
  // from the path when it started fading over `blend_s_`.
  struct Offset {
    Eigen::Vector3d position = Eigen::Vector3d::Zero();
    Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();  ///< robot = rotation · path
    double grasp = 0;
  };
  std::array<Offset, 2> offset_;
  double blend_s_ = 0, blended_s_ = 0;
  std::size_t segment_end_ = 0;              ///< last index of the segment under way
  std::array<std::size_t, 2> follow_{0, 0};  ///< per arm: the point it is driven along
  std::array<double, 2> follow_t_{0, 0};     ///< per arm: the path time reached [s]
  std::array<bool, 2> hold_{false, false};   ///< an arm already past the segment holds where it is
  std::array<ArmPose, 2> held_;
  // A replay's approach onto its first pose.
  std::array<ArmPose, 2> approach_;
  bool approaching_ = false;
  double last_cycle_ = -1;
  bool segment_done_ = false;
  // In-situ recording (time since its start, both arms) and its replay.
  std::vector<std::pair<double, std::array<ArmPose, 2>>> recording_;
  bool recording_on_ = false, replaying_ = false;
  double record_start_ = 0, replay_start_ = 0;
};

}  // namespace hubot::execution
