// learner: records demonstrations in-situ from the robot and landmark topics, learns the task
// on request, writes the model file and publishes the guiding path (latched, so a late joiner
// gets it). A thin adapter around libhubot_learning; learning runs on the component's own thread.
#include <spdlog/spdlog.h>

#include <array>
#include <filesystem>
#include <hubot/core/pose.hpp>
#include <hubot/core/rig_file.hpp>
#include <hubot/idl/msg_eigen.hpp>
#include <hubot/idl/msgs.hpp>
#include <hubot/idl/topics.hpp>
#include <hubot/runtime/component.hpp>
#include <optional>

#include "hubot/learning/task_model.hpp"

namespace hubot::components {

using namespace hubot::learning;

class Learner : public Component {
 public:
  static ComponentSpec spec() {
    return ComponentSpec("learner",
                         "Records demonstrations, learns the task, publishes the guiding path")
        .input(topics::robot_measured_cp, "sensor", "both arms, for demonstrations")
        .input(topics::vision_landmarks, "sensor", "markers 0-3 in the task frame")
        .optional_input(topics::learner_command, "default",
                        "start/stop/discard a demonstration, learn")
        .optional_input(topics::arbiter_state, "sensor",
                        "demonstrations are recorded only while fully manual")
        .output(topics::learner_guiding_path, "latched", "the learned path, anchored")
        .sole_writer(topics::learner_guiding_path)
        .rate(topics::learner_guiding_path,
              [](const ParamMap&) {
                return PortRate{0, {}, 0};
              })  // when anchored anew
        .param_string("model", "", "task model file: loaded at start, written after learning")
        .param_bool(
            "learn_new_model", false,
            "the model file may not exist yet: it is written by in-situ learning (otherwise a "
            "model file that does not exist stops the launch)")
        .param_double("sample_rate", 50.0, "Hz", {1.0, 1000.0}, "demonstration sampling rate")
        .param_double("safety_mm", 20.0, "mm", {0.1, 1000.0}, "segmentation safety distance")
        .param_double("hysteresis_mm", 5.0, "mm", {0.0, 1000.0}, "segmentation hysteresis")
        .param_int("min_states", 2, "", {1, 50}, "fewest CHMM states per surgeme")
        .param_int("max_states", 8, "", {1, 50}, "most CHMM states per surgeme")
        .param_bool("wait_for_sites", false,
                    "publish the path only once both site landmarks are seen whole (confidence >= "
                    "0.6), and "
                    "again, re-anchored, when one moves by more than 2 mm while the arbiter is "
                    "fully manual, "
                    "at most once a second (vision in the graph)")
        .rig()
        .run_on_own_thread();
  }

  explicit Learner(Context& ctx)
      : ctx_(ctx),
        out_(ctx.publisher(topics::learner_guiding_path)),
        model_file_(ctx.param<std::string>("model")),
        rate_(ctx.param<double>("sample_rate")),
        wait_for_sites_(ctx.param<bool>("wait_for_sites")) {
    options_.segmentation.safety_mm = ctx.param<double>("safety_mm");
    options_.segmentation.hysteresis_mm = ctx.param<double>("hysteresis_mm");
    options_.min_states = static_cast<int>(ctx.param<std::int64_t>("min_states"));
    options_.max_states = static_cast<int>(ctx.param<std::int64_t>("max_states"));
    if (options_.max_states < options_.min_states)
      throw std::invalid_argument("max_states is below min_states");
    if (!model_file_.empty() && !std::filesystem::exists(model_file_) &&
        !ctx.param<bool>("learn_new_model"))
      throw std::invalid_argument(
          "model: no file '" + model_file_ +
          "' (learn one with 'hubot learn', or set learn_new_model: true to learn it in situ)");
    ctx.subscribe(topics::robot_measured_cp, [this](const msg::RobotState& s) { on_robot(s); });
    ctx.subscribe(topics::vision_landmarks, [this](const msg::Landmarks& l) { on_landmarks(l); });
    ctx.subscribe(topics::arbiter_state, [this](const msg::ArbiterState& a) {
      fully_manual_ = a.mode() == msg::MODE_FULLY_MANUAL;
      if (wait_for_sites_ && fully_manual_) anchor_on_sites();
    });
    ctx.subscribe(topics::learner_command, [this](const msg::LearnerCommand& c) { on_command(c); });
    ctx.timer(
        std::chrono::nanoseconds(static_cast<std::int64_t>(1e9 / rate_)), [this] { sample(); },
        "sample");
  }

  void on_start() override {
    if (model_file_.empty() || !std::filesystem::exists(model_file_)) return;
    model_ = load_task_model(model_file_, rig_);  // a bad file stops the launch, with its place
    ctx_.log().info("loaded {} ({} surgemes)", model_file_, model_->surgemes.size());
    if (wait_for_sites_)
      ctx_.log().info("waiting for both site landmarks before publishing the path");
    else
      publish();
  }

 private:
  void on_landmarks(const msg::Landmarks& l) {
    // Landmarks in another frame (a camera's, before hand-eye calibration) are not robot positions.
    if (!in_task_frame(l.header().frame_id())) {
      if (refused_frame_.value() == 0)
        ctx_.log().error("landmarks in frame '{}' refused: demonstrations are in '{}'",
                         l.header().frame_id(), kTaskFrame);
      refused_frame_.add();
      return;
    }
    for (const auto& m : l.items()) {
      if (!(m.confidence() > 0.0f)) continue;
      builder_.marker(static_cast<int>(m.id()), from_msg(m.position()));
      // A site is anchored on only when seen whole (a partly hidden one is less certain).
      if ((m.id() == 2 || m.id() == 3) && m.confidence() >= kAnchorConfidence)
        whole_site_[m.id() - 2] = from_msg(m.position());
    }
    if (wait_for_sites_ && (!anchored_ || fully_manual_)) anchor_on_sites();
  }

  /// wait_for_sites: the path on the sites seen whole, first once both are, then whenever one
  /// has moved by more than 2 mm, at most once a second (called only while the arbiter is fully
  /// manual, or before the first).
  void anchor_on_sites() {
    if (!model_ || !whole_site_[0] || !whole_site_[1]) return;
    const Eigen::Vector3d s2 = *whole_site_[0], s3 = *whole_site_[1];
    const double now = static_cast<double>(ctx_.now().count()) * 1e-9;
    if (anchored_ &&
        ((s2 - anchored_on_[0]).norm() <= 0.002 && (s3 - anchored_on_[1]).norm() <= 0.002))
      return;
    if (anchored_ && now - anchored_at_ < 1.0) return;
    anchored_ = true;
    anchored_at_ = now;
    anchored_on_ = {s2, s3};
    ctx_.log().info(
        "path anchored on the sites seen: [{:.4f}, {:.4f}, {:.4f}] and [{:.4f}, {:.4f}, {:.4f}]",
        s2.x(), s2.y(), s2.z(), s3.x(), s3.y(), s3.z());
    publish();
  }

  void on_robot(const msg::RobotState& s) {
    DemonstrationBuilder::RobotRow x;
    for (int arm = 0; arm < 2; ++arm) {
      const auto& a = s.arms()[static_cast<std::size_t>(arm)];
      put_arm_pose(x, arm, from_msg(a.tip(), a.grasp()));
    }
    builder_.robot(x, s.valid());
  }
  void on_command(const msg::LearnerCommand& c) {
    switch (c.action()) {
      case msg::LEARNER_START_DEMONSTRATION:
        builder_.clear();
        recording_ = true;
        ctx_.log().info("recording demonstration {}", demos_.size() + 1);
        break;
      case msg::LEARNER_STOP_DEMONSTRATION:
        recording_ = false;
        keep();
        break;
      case msg::LEARNER_DISCARD_DEMONSTRATION:
        recording_ = false;
        builder_.clear();
        break;
      case msg::LEARNER_LEARN:
        learn_now();
        break;
    }
  }

  void sample() {
    // A demonstration is the surgeon's motion: nothing is recorded while Hubot guides or moves.
    if (recording_ && fully_manual_)
      builder_.sample(static_cast<double>(ctx_.now().count()) * 1e-9);
  }
  void keep() {
    const std::string name = "in-situ demonstration " + std::to_string(demos_.size() + 1);
    try {
      demos_.push_back(builder_.finish(name, rig_));
    } catch (const DataError& e) {
      builder_.clear();
      ctx_.log().warn("demonstration not kept: {}", e.what());
      return;
    }
    builder_.clear();
    ctx_.log().info("kept {} ({} samples)", demos_.back().name, demos_.back().size());
  }
  void learn_now() {
    if (demos_.empty()) {
      ctx_.log().warn("nothing to learn from: record demonstrations first");
      return;
    }
    try {
      model_ = learn(demos_, options_);
    } catch (const std::exception& e) {
      // Inconsistent demonstrations are the surgeon's to redo, not a reason to stop the rig.
      ctx_.log().error("learning failed: {}", e.what());
      return;
    }
    if (!model_file_.empty()) {
      try {
        save_task_model(*model_, model_file_, rig_);
      } catch (const DataError& e) {
        // The path is still good to guide with; the surgeon must know the file is missing.
        ctx_.log().error("{}", e.what());
      }
    }
    ctx_.log().info("learned {} surgemes from {} demonstrations", model_->surgemes.size(),
                    demos_.size());
    publish();
  }

  void publish() {
    SiteLandmarks sites = model_->demonstrated;
    if (wait_for_sites_ && anchored_) {
      sites.lm2 = anchored_on_[0];
      sites.lm3 = anchored_on_[1];
    } else {
      if (builder_.marker_seen(2)) sites.lm2 = builder_.marker_position(2);
      if (builder_.marker_seen(3)) sites.lm3 = builder_.marker_position(3);
    }
    std::vector<GuidingPoint> points;
    GuidingStates states;
    try {
      check_site_landmarks(sites, "the landmarks seen", rig_);
      points = guiding_path(*model_, sites);
      check_guiding_path(points, rig_);
      states = guiding_states(*model_, points);
    } catch (const DataError& e) {
      ctx_.log().error("no guiding path published: {}",
                       e.what());  // the arbiter stays fully manual
      return;
    }
    msg::GuidingPath path;
    set_stamp(path.header(), ctx_.now());
    path.header().frame_id(std::string(kTaskFrame));
    to_msg(sites.lm2, path.sites()[0]);  // the arbiter keeps its tools clear of them, camera or not
    to_msg(sites.lm3, path.sites()[1]);
    for (const auto& p : points) {
      for (int arm = 0; arm < 2; ++arm) {
        const ArmPose pose = arm_pose(p.x, arm);
        PathPoint point;
        point.t = p.t;
        point.position = pose.position;
        point.orientation = pose.orientation;
        point.grasp = pose.grasp;
        point.surgeme = static_cast<unsigned>(p.surgeme);
        point.automated = p.label != Label::kManual;
        point.covariance = p.position_covariance[arm];
        msg::PathPoint q;
        to_msg(point, q);
        q.grasp_variance(p.grasp_variance[arm]);
        path.arms()[static_cast<std::size_t>(arm)].points().push_back(q);
      }
    }
    // The CHMM states on the path, for the arbiter's forward algorithm.
    path.state_step(states.step_s);
    for (const auto& g : states.states) {
      msg::ProgressState q;
      q.surgeme(static_cast<std::uint32_t>(g.surgeme));
      q.stay(g.stay);
      q.first(static_cast<std::uint32_t>(g.first));
      q.last(static_cast<std::uint32_t>(g.last));
      for (std::size_t arm = 0; arm < 2; ++arm)
        for (int r = 0; r < 4; ++r) {
          q.arms()[arm].mean()[static_cast<std::size_t>(r)] = g.mean[arm](r);
          for (int c = 0; c < 4; ++c)
            q.arms()[arm].covariance()[static_cast<std::size_t>(4 * r + c)] =
                g.covariance[arm](r, c);
        }
      path.states().push_back(q);
    }
    out_.publish(path);
  }

  Context& ctx_;
  const Rig rig_ = rig_of(ctx_.param<std::string>("rig"));  // its task frame, each arm's reach
  Publisher<msg::GuidingPath> out_;
  std::string model_file_;
  double rate_;
  bool wait_for_sites_;
  static constexpr float kAnchorConfidence = 0.6f;
  bool anchored_ = false;  // wait_for_sites: published on sites seen
  double anchored_at_ = 0;
  std::array<Eigen::Vector3d, 2> anchored_on_;
  std::array<std::optional<Eigen::Vector3d>, 2> whole_site_;
  LearnOptions options_;
  DemonstrationBuilder builder_;
  bool recording_ = false;
  bool fully_manual_ = true;  // until an arbiter says otherwise (no arbiter: always manual)
  std::vector<Demonstration> demos_;
  std::optional<TaskModel> model_;
  Counter refused_frame_ = ctx_.counter("landmarks refused (not in the task frame)");
};

}  // namespace hubot::components

HUBOT_REGISTER_COMPONENT(hubot::components::Learner)
