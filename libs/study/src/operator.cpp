#include "hubot/study/operator.hpp"

#include <algorithm>
#include <cmath>

namespace hubot::study {

double fitts_time(double distance, double width, double a, double b) {
  if (!(width > 0)) return a;
  return a + b * std::log2(std::max(0.0, distance) / width + 1.0);
}

double min_jerk(double tau) {
  const double s = std::clamp(tau, 0.0, 1.0);
  return s * s * s * (10.0 - 15.0 * s + 6.0 * s * s);
}

double practice_factor(int trial, double rate) {
  return std::pow(static_cast<double>(std::max(1, trial)), -rate);
}

Operator::Operator(std::vector<Step> script, const OperatorParams& params,
                   std::array<Eigen::Matrix3d, 2> robot_to_hand, const Eigen::Vector3d& workspace,
                   const Eigen::Vector3d& view_axis, int trial, std::uint64_t seed)
    : script_(std::move(script)),
      p_(params),
      to_hand_(robot_to_hand),
      half_(workspace),
      rng_(seed) {
  view_ = view_axis.norm() > 0 ? view_axis.normalized() : Eigen::Vector3d::UnitZ();
  const double f = practice_factor(trial, p_.practice);
  p_.fitts_b *= f;
  p_.plan_pause *= f;
  p_.search_pause *= f;
  action_.jaw = {0.8, 0.8};  // the handles start open
}

double Operator::lognormal_pause(double mean) {
  if (!(mean > 0)) return 0;
  // A pause varies from one to the next (coefficient of variation 0.5) around its mean.
  const double cv = 0.5, s2 = std::log(1 + cv * cv);
  return mean * std::exp(-0.5 * s2 + std::sqrt(s2) * normal_(rng_));
}

Eigen::Vector3d endpoint_error(const Eigen::Vector3d& displacement, double duration,
                               const OperatorParams& p, bool left_hand,
                               const Eigen::Vector3d& view_axis, std::mt19937_64& rng) {
  // Signal-dependent noise: the sd grows with the movement's mean speed (Schmidt's law).
  double sd = p.noise_floor + p.motor_noise * displacement.norm() / std::max(duration, 1e-3);
  if (left_hand) sd *= p.nondominant;
  std::normal_distribution<double> normal(0.0, 1.0);
  Eigen::Vector3d n(normal(rng), normal(rng), normal(rng));
  n *= sd;
  // Along the screen's depth axis the hand is guided by a poorer depth cue.
  const Eigen::Vector3d v = view_axis.normalized();
  return n + (p.depth_factor - 1.0) * n.dot(v) * v;
}

void Operator::plan_submovement(const Perception& p, const Eigen::Vector3d& aim, double width,
                                bool correction) {
  // Aimed by the eye-hand loop that guides the movement on the screen: its endpoint errs by
  // the motor noise; the depth misjudged at a glance enters where the surgeon judges arrival.
  const Eigen::Vector3d d = aim - p.tool[arm_];
  const Eigen::Vector3d hand_d = to_hand_[arm_] * d;
  // Fitts' intercept is the time to initiate and home in on an aimed movement: a correction
  // follows its feedback pause within the same movement and pays only the slope's share, and
  // no correction is shorter than kShortestSubmovement.
  double mt = correction
                  ? std::max(kShortestSubmovement, fitts_time(d.norm(), width, 0.0, p_.fitts_b))
                  : fitts_time(d.norm(), width, p_.fitts_a, p_.fitts_b);
  // A minimum-jerk movement peaks at 1.875 times its mean speed: no faster than the hand can.
  mt = std::max(mt, 1.875 * hand_d.norm() / p_.hand_speed);
  const Eigen::Vector3d endpoint = aim + endpoint_error(d, mt, p_, arm_ == 0, view_, rng_);
  hand_from_ = action_.hand[arm_];
  hand_to_ = hand_from_ + to_hand_[arm_] * (endpoint - p.tool[arm_]);
  elapsed_ = 0;
  duration_ = mt;
  phase_ = Phase::kMove;
  ++counts_.submovements;
}

bool Operator::arrived(const Perception& p) const {
  const Step& s = script_[next_];
  return (s.target - p.tool[s.arm]).norm() <= 0.5 * s.width;
}

Eigen::Vector3d Operator::seen_offset(const Perception& p, const Step& s) {
  // Judged by eye: the depth of tool against target is seen poorly, and the same way for as
  // long as one looks at the same scene.
  const std::size_t step = static_cast<std::size_t>(&s - script_.data());
  if (step != fixation_step_ || (p.tool[s.arm] - fixation_tool_).norm() > kSameScene ||
      fixation_look_ != looks_) {
    fixation_look_ = looks_;
    fixation_step_ = step;
    fixation_tool_ = p.tool[s.arm];
    fixation_depth_ = p_.depth_perception * normal_(rng_);
  }
  return (s.target - p.tool[s.arm]) + fixation_depth_ * view_;
}

bool Operator::judged_there(const Perception& p) {
  const Step& s = script_[next_];
  return seen_offset(p, s).norm() <= 0.5 * s.width;
}

void Operator::resume(const Perception& p) {
  // The robot has moved the tools on: the surgeon looks at where they are and goes on from the
  // furthest movement it sees made — up to the first jaw action not done (the robot does not
  // act with the jaws for it) or request — rather than from where it had stopped.
  std::size_t furthest = next_;
  for (std::size_t k = next_; k < script_.size(); ++k) {
    const Step& s = script_[k];
    if (s.kind == Step::Kind::kGrasp || s.kind == Step::Kind::kRelease) {
      if (std::abs(p.jaw[s.arm] - s.jaw) >= 0.15) break;
      continue;
    }
    if (s.kind != Step::Kind::kMove) break;
    // Near enough to go on from (judged with one look): done, or only a correction away.
    if (seen_offset(p, s).norm() <= std::max(s.width, kNearEnough)) furthest = k;
  }
  for (std::size_t k = next_; k < furthest; ++k)
    if (script_[k].kind != Step::Kind::kMove) action_.jaw[script_[k].arm] = script_[k].jaw;
  next_ = furthest;
  begin_step(p);
}

void Operator::begin_step(const Perception& p) {
  missed_ = false;
  // What is already done (the robot took the tools there on its own) is not done again.
  while (next_ < script_.size()) {
    const Step& s = script_[next_];
    const bool jaws_step = s.kind == Step::Kind::kGrasp || s.kind == Step::Kind::kRelease;
    const bool jaw_done = jaws_step && std::abs(p.jaw[s.arm] - s.jaw) < 0.15;
    if ((s.kind == Step::Kind::kMove && judged_there(p)) || jaw_done) {
      action_.jaw[s.arm] = s.kind == Step::Kind::kMove ? action_.jaw[s.arm] : s.jaw;
      ++next_;
      continue;
    }
    break;
  }
  if (next_ >= script_.size()) return;
  const Step& s = script_[next_];
  arm_ = s.arm;
  phase_ = Phase::kPlan;
  timer_ = lognormal_pause(p_.plan_pause) + (s.search ? lognormal_pause(p_.search_pause) : 0.0);
  if (s.kind == Step::Kind::kRecordStart || s.kind == Step::Kind::kRecordStop ||
      s.kind == Step::Kind::kReplay)
    timer_ = kButtonTime;  // a press on the console, no planning
}

bool Operator::needs_clutch(int arm) const {
  // Near the edge of the workspace and still going outward.
  const double tau = std::min(1.0, (elapsed_ + 0.01) / std::max(duration_, 1e-3));
  const Eigen::Vector3d next = hand_from_ + min_jerk(tau) * (hand_to_ - hand_from_);
  const Eigen::Vector3d now = action_.hand[arm];
  for (int i = 0; i < 3; ++i) {
    const double out = std::abs(now[i]) / half_[i];
    if (out >= p_.clutch_at && std::abs(next[i]) > std::abs(now[i])) return true;
  }
  return false;
}

const Action& Operator::step(double dt, const Perception& p) {
  action_.request = Action::Request::kNone;  // a request lasts one cycle
  if (!started_) {
    started_ = true;
    begin_step(p);
  }
  if (done()) return action_;
  const Step& s = script_[next_];
  if (p.robot_moves_itself) {
    // The robot moves on its own: hands at rest (the clutch let go), the jaws as the robot holds
    // them.
    if (phase_ != Phase::kWatch) {
      action_.clutch = {false, false};
      phase_ = Phase::kWatch;
    }
    for (int a = 0; a < 2; ++a) action_.jaw[a] = p.jaw[a];
    return action_;
  }
  if (phase_ == Phase::kWatch) {
    resume(p);  // it takes up the task where the robot has left it
    return action_;
  }
  switch (phase_) {
    case Phase::kPlan:
      if ((timer_ -= dt) > 0) break;
      if (s.kind == Step::Kind::kRecordStart || s.kind == Step::Kind::kRecordStop) {
        action_.request = s.kind == Step::Kind::kRecordStart ? Action::Request::kRecordStart
                                                             : Action::Request::kRecordStop;
        ++next_;
        begin_step(p);
      } else if (s.kind == Step::Kind::kReplay) {
        action_.request = Action::Request::kReplay;
        replay_from_ = last_tool_ = p.tool;
        replay_moved_ = false;
        still_for_ = watched_for_ = glance_ = 0;
        phase_ = Phase::kReplay;
      } else if (s.kind == Step::Kind::kMove && judged_there(p)) {
        ++next_;
        begin_step(p);
      } else if (s.kind != Step::Kind::kMove && !missed_ && judged_there(p)) {
        action_.jaw[arm_] = s.jaw;  // at the object: act
        phase_ = Phase::kJaw;
        timer_ = p_.jaw_time;
      } else {
        // After a miss it knows the jaws are not on the object: it aims again before closing.
        plan_submovement(p, s.target, s.width, missed_);
        missed_ = false;
      }
      break;
    case Phase::kMove:
      if (needs_clutch(arm_)) {
        action_.clutch[arm_] = true;
        clutch_to_ = Eigen::Vector3d::Zero();
        phase_ = Phase::kClutch;
        timer_ = p_.clutch_pause;
        ++counts_.clutches;
        break;
      }
      elapsed_ += dt;
      action_.hand[arm_] = hand_from_ + min_jerk(elapsed_ / duration_) * (hand_to_ - hand_from_);
      if (elapsed_ >= duration_) {
        ++looks_;  // the movement ends: a new look at where it landed
        phase_ = Phase::kFeedback;
        timer_ = p_.feedback;
      }
      break;
    case Phase::kFeedback: {
      if ((timer_ -= dt) > 0) break;
      if (judged_there(p)) {
        if (s.kind == Step::Kind::kMove) {
          ++next_;
          begin_step(p);
        } else {
          action_.jaw[arm_] = s.jaw;
          phase_ = Phase::kJaw;
          timer_ = p_.jaw_time;
        }
      } else {
        ++counts_.corrections;
        plan_submovement(p, s.target, s.width, true);
      }
      break;
    }
    case Phase::kJaw:
      // Closing or opening the handle takes its time; then it waits (2 s at most) for the jaws.
      if ((timer_ -= dt) > 0) break;
      if (std::abs(p.jaw[arm_] - s.jaw) > 0.15 && timer_ > -2.0) break;
      if (s.kind == Step::Kind::kGrasp && !arrived(p)) {
        // The jaws closed beside the object: open, look again, aim again.
        ++counts_.missed_grasps;
        fixation_step_ =
            static_cast<std::size_t>(-1);  // it knows now it was not there: it looks again
        missed_ = true;                    // ... and aims again
        action_.jaw[arm_] = s.reopen;
        phase_ = Phase::kPlan;
        timer_ = p_.jaw_time + lognormal_pause(p_.search_pause);
        break;
      }
      ++next_;
      begin_step(p);
      break;
    case Phase::kClutch: {
      // Clutched: the hand goes back toward the middle of the workspace; the tool stays.
      Eigen::Vector3d& h = action_.hand[arm_];
      const Eigen::Vector3d back = clutch_to_ - h;
      const double step_len = p_.hand_speed * dt;
      h += back.norm() > step_len ? back * (step_len / back.norm()) : back;
      if (back.norm() <= step_len && (timer_ -= dt) <= 0) {
        action_.clutch[arm_] = false;
        plan_submovement(p, s.target, s.width);  // the rest of the movement, from here
      }
      break;
    }
    case Phase::kReplay: {
      // The robot replays the recording: hands at rest until it has moved and come back to rest.
      watched_for_ += dt;
      for (int a = 0; a < 2; ++a)
        replay_moved_ = replay_moved_ || (p.tool[a] - replay_from_[a]).norm() > 0.005;
      // Looked at every 0.1 s: less than 0.5 mm since the last look is at rest.
      if ((glance_ += dt) >= 0.1) {
        glance_ = 0;
        double moved = 0;
        for (int a = 0; a < 2; ++a) moved = std::max(moved, (p.tool[a] - last_tool_[a]).norm());
        last_tool_ = p.tool;
        still_for_ = moved < 0.0005 ? still_for_ + 0.1 : 0.0;
      }
      // It recorded a loop: the replay is over when the tools are back where they were, at rest.
      bool back = true;
      for (int a = 0; a < 2; ++a) back = back && (p.tool[a] - replay_from_[a]).norm() < 0.005;
      if ((replay_moved_ && back && still_for_ >= 0.3 - 1e-9) || watched_for_ > kReplayPatience) {
        ++next_;
        begin_step(p);
      }
      break;
    }
    case Phase::kWatch:
      break;
  }
  return action_;
}

}  // namespace hubot::study
