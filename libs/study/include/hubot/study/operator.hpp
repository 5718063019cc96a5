// A simulated surgeon at the console, as a human-factors model (docs/study.md gives the source
// of each mechanism): the task is a script of steps — aimed movements of one tool at a time,
// and actions of the jaws — and each movement is made of sub-movements:
//  - its duration from Fitts' law on the distance and the target's width (the speed–accuracy
//    trade-off), its profile minimum-jerk;
//  - its endpoint off the aim by signal-dependent motor noise (larger when faster), more along
//    the screen's depth axis (a stereo screen gives depth poorly), more for the non-dominant
//    hand;
//  - then a pause to see where the tool landed, and a corrective sub-movement if it is not
//    within the target — judged by eye, so a depth error can pass unseen, and a grasp can miss;
//  - pauses to plan each step and to search before grasping, handing over and releasing;
//  - clutching when a hand nears the edge of the master's workspace;
//  - practice: pauses and the Fitts slope shrink with the trial number (power law).
// It perceives what a person would — the tools on the screen, the robot moving by itself, the
// mode — and nothing of Hubot's path or of what Hubot would do. Plain C++/Eigen, no DDS; the
// sim_operator component is its adapter on the simulated rig.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

namespace hubot::study {

/// Fitts' law, Shannon form: MT = a + b · log2(D / W + 1) [s].
double fitts_time(double distance, double width, double a, double b);

/// The minimum-jerk profile: 0 at 0, 1 at 1, zero velocity and acceleration at both ends.
double min_jerk(double tau);

/// The power law of practice: the factor n^-rate of trial n (1, 2, ...).
double practice_factor(int trial, double rate);

struct OperatorParams;

/// The endpoint error of an aimed movement of `displacement` made in `duration` s: motor noise
/// whose sd grows with the mean speed (sd = floor + k · D / MT), `depth_factor` times larger
/// along the view axis, `nondominant` times larger for the left hand.
Eigen::Vector3d endpoint_error(const Eigen::Vector3d& displacement, double duration,
                               const OperatorParams& p, bool left_hand,
                               const Eigen::Vector3d& view_axis, std::mt19937_64& rng);

/// One subject's way of working (drawn from a Population).
struct OperatorParams {
  double fitts_a = 0.25;            ///< [s] Fitts intercept
  double fitts_b = 0.20;            ///< [s/bit] Fitts slope
  double motor_noise = 0.05;        ///< [s] endpoint sd per unit of mean speed (sd = k · D / MT)
  double noise_floor = 0.0004;      ///< [m] endpoint sd of a movement, however slow
  double depth_factor = 2.5;        ///< errors along the view axis, this times the lateral ones
  double depth_perception = 0.004;  ///< [m] sd of the judged depth of tool against target
  double nondominant = 1.3;   ///< the left (non-dominant) hand's noise, this times the right's
  double feedback = 0.25;     ///< [s] seeing where a sub-movement landed before correcting
  double plan_pause = 0.8;    ///< [s] mean pause to plan each step
  double search_pause = 2.0;  ///< [s] mean search before a grasp, hand-over or release
  double jaw_time = 0.4;      ///< [s] to close or open the handle
  double clutch_at = 0.75;    ///< clutches when a hand is this far out in its workspace (0..1)
  double clutch_pause = 0.3;  ///< [s] pressing and releasing the clutch
  double hand_speed = 0.25;   ///< [m/s] fastest hand motion
  double practice = 0.2;      ///< power-law rate of practice
  bool experienced = false;
};

/// A step of a task script.
struct Step {
  /// kRecordStart / kRecordStop / kReplay: the arbiter's in-situ recording and replay (fully
  /// manual), asked from the console; after kReplay it watches the robot until it has moved and
  /// come back to rest where it was (the recording is a loop).
  enum class Kind { kMove, kGrasp, kRelease, kRecordStart, kRecordStop, kReplay };
  Kind kind = Kind::kMove;
  int arm = 0;  ///< 0 left, 1 right
  Eigen::Vector3d target =
      Eigen::Vector3d::Zero();  ///< [m], task frame (kMove; where the jaws act otherwise)
  double width = 0.01;          ///< [m] the target's size: done within width / 2
  double jaw = 0.8;     ///< [rad] the jaw angle the step leaves (kGrasp closed, kRelease open)
  double reopen = 0.8;  ///< [rad] kGrasp: the jaws opened again after a miss
  bool search = false;  ///< a search pause first (aligning the jaws on an object)
  std::string name;
};

/// What the operator perceives each cycle.
struct Perception {
  std::array<Eigen::Vector3d, 2> tool{Eigen::Vector3d::Zero(),
                                      Eigen::Vector3d::Zero()};  ///< task frame [m]
  std::array<double, 2> jaw{0, 0};                               ///< [rad]
  bool robot_moves_itself = false;  ///< the screen's mode cue: AUTOMATED
};

/// What the operator does each cycle.
struct Action {
  std::array<Eigen::Vector3d, 2> hand{Eigen::Vector3d::Zero(),
                                      Eigen::Vector3d::Zero()};  ///< master frame [m]
  std::array<double, 2> jaw{0.8, 0.8};  ///< [rad] the jaw angle its handles ask for
  std::array<bool, 2> clutch{false, false};
  /// Asked of the arbiter this cycle: none, or the recording or replay request of the step.
  enum class Request { kNone, kRecordStart, kRecordStop, kReplay } request = Request::kNone;
};

/// The operator's counts, for the trial's report.
struct OperatorCounts {
  int submovements = 0, corrections = 0, missed_grasps = 0, clutches = 0;
};

class Operator {
 public:
  /// `robot_to_hand[a]`: a tool displacement (task frame) as the hand displacement that makes
  /// it (master frame: the teleoperation's rotation over its scale). `workspace`: the master's
  /// half-extents [m]. `view_axis`: the endoscope's viewing direction, task frame. `trial`:
  /// 1, 2, ... for practice.
  Operator(std::vector<Step> script, const OperatorParams& params,
           std::array<Eigen::Matrix3d, 2> robot_to_hand, const Eigen::Vector3d& workspace,
           const Eigen::Vector3d& view_axis, int trial, std::uint64_t seed);

  /// One cycle of `dt` seconds.
  const Action& step(double dt, const Perception& p);

  bool done() const { return next_ >= script_.size(); }
  std::size_t step_index() const { return next_; }
  /// The step under way (not done()).
  const Step& current() const { return script_[next_]; }
  const OperatorCounts& counts() const { return counts_; }
  /// The effective parameters of this trial (practice applied).
  const OperatorParams& params() const { return p_; }

 private:
  enum class Phase { kPlan, kMove, kFeedback, kJaw, kClutch, kWatch, kReplay };
  static constexpr double kButtonTime = 0.3;  // [s] a press on the console
  static constexpr double kShortestSubmovement =
      0.2;  // [s] a corrective sub-movement (Meyer et al. 1988: 150–250 ms)
  static constexpr double kSameScene =
      0.0005;  // [m] a tool that moved less is seen as before (one fixation)
  static constexpr double kNearEnough =
      0.01;  // [m] after automation: a target this near is where it goes on from
  static constexpr double kReplayPatience = 60;  // [s] it stops watching a replay that never ends
  void begin_step(const Perception& p);
  /// Back from watching the robot: on from the furthest movement it has already made.
  void resume(const Perception& p);
  /// `correction`: a corrective sub-movement, whose initiation Fitts' intercept already paid for.
  void plan_submovement(const Perception& p, const Eigen::Vector3d& aim, double width,
                        bool correction = false);
  /// The tool within the step's target, in truth (a grasp takes the object) and as judged by eye.
  bool arrived(const Perception& p) const;
  bool judged_there(const Perception& p);
  /// Where the tool is against the step's target as seen: the true offset, plus one depth
  /// error per fixation (a new look after each sub-movement, when the tool was moved, or at
  /// another target).
  Eigen::Vector3d seen_offset(const Perception& p, const Step& s);
  double lognormal_pause(double mean);
  bool needs_clutch(int arm) const;

  std::vector<Step> script_;
  OperatorParams p_;
  std::array<Eigen::Matrix3d, 2> to_hand_;
  Eigen::Vector3d half_, view_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};

  std::size_t next_ = 0;
  Phase phase_ = Phase::kPlan;
  double timer_ = 0;  // time left in a pause, a jaw action or a clutch [s]
  bool started_ = false;
  // The current sub-movement: the hand from start to end over duration, minimum-jerk.
  int arm_ = 0;
  Eigen::Vector3d hand_from_ = Eigen::Vector3d::Zero(), hand_to_ = Eigen::Vector3d::Zero();
  double elapsed_ = 0, duration_ = 0;
  Eigen::Vector3d clutch_to_ = Eigen::Vector3d::Zero();
  // Watching a replay: where the tools were when it was asked, whether they have moved, how long
  // still.
  std::array<Eigen::Vector3d, 2> replay_from_{Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()},
      last_tool_{Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  bool replay_moved_ = false;
  double still_for_ = 0, watched_for_ = 0, glance_ = 0;
  // The current fixation: the step and tool position it was taken at, and its depth error [m].
  std::size_t fixation_step_ = static_cast<std::size_t>(-1);
  Eigen::Vector3d fixation_tool_ = Eigen::Vector3d::Zero();
  double fixation_depth_ = 0;
  int looks_ = 0, fixation_look_ = -1;  // a new look after each sub-movement
  bool missed_ = false;                 // the jaws just closed beside the object
  Action action_;
  OperatorCounts counts_;
};

}  // namespace hubot::study
