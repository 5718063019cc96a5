#include "hubot/execution/arbiter.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "hubot/core/realtime.hpp"

namespace hubot::execution {

namespace {

ArmPose pose_of(const PathPoint& p) { return {p.position, p.orientation, p.grasp}; }

/// `from` moved toward `to` by at most the given amounts.
ArmPose toward(const ArmPose& from, const ArmPose& to, double dp, double dr, double dg) {
  ArmPose out = to;
  const Eigen::Vector3d d = to.position - from.position;
  if (d.norm() > dp) out.position = from.position + d * (dp / d.norm());
  const double angle = from.orientation.angularDistance(to.orientation);
  if (angle > dr) out.orientation = from.orientation.slerp(dr / angle, to.orientation);
  out.grasp = from.grasp + std::clamp(to.grasp - from.grasp, -dg, dg);
  return out;
}

/// How far `t` is between `t0` and `t1`, in [0, 1].
double fraction(double t, double t0, double t1) {
  return t1 > t0 ? std::clamp((t - t0) / (t1 - t0), 0.0, 1.0) : 1.0;
}

bool reached(const ArmPose& a, const ArmPose& b) {
  return (a.position - b.position).norm() < 1e-6 &&
         a.orientation.angularDistance(b.orientation) < 1e-5 && std::abs(a.grasp - b.grasp) < 1e-5;
}

}  // namespace

Arbiter::Arbiter(const ArbiterOptions& o)
    : o_(o),
      windowed_(o.progress),
      forward_(o.forward),
      teleop_{Teleoperation(o.frames[0], o.scale), Teleoperation(o.frames[1], o.scale)} {
  for (int k = 0; k < 2; ++k) {
    char why[120];
    std::snprintf(why, sizeof why,
                  "site landmark %d not seen for %.1f s (the path is anchored on it)", k + 2,
                  o.site_timeout_s);
    site_lost_reason_[static_cast<std::size_t>(k)] = why;
  }
  // An in-situ recording's room, made once here (untouched pages cost no memory until used):
  // `max_recording_s` at the cycle's 1 kHz, and a tenth more for cycles run between states.
  recording_.reserve(static_cast<std::size_t>(std::clamp(o.max_recording_s, 0.0, 3600.0) * 1100.0) +
                     16);
  char why[120];
  std::snprintf(why, sizeof why, "the pedals not heard for %.1f s (their device unplugged?)",
                o.pedals_timeout_s);
  pedals_lost_reason_ = why;
  std::snprintf(why, sizeof why,
                "no landmarks for %.1f s (vision gone?): no automated motion without them",
                o.landmarks_timeout_s);
  landmarks_lost_reason_ = why;
}

std::string_view Arbiter::pedals_lost(double now_s) const {
  if (!(o_.pedals_timeout_s > 0) || pedals_time_ < 0 || now_s - pedals_time_ <= o_.pedals_timeout_s)
    return {};
  return pedals_lost_reason_;
}

std::string_view Arbiter::site_lost(double now_s) const {
  if (o_.landmarks_timeout_s > 0 && sites_.heard_s >= 0 &&
      now_s - sites_.heard_s > o_.landmarks_timeout_s)
    return landmarks_lost_reason_;
  if (!(o_.site_timeout_s > 0)) return {};
  for (std::size_t k = 0; k < 2; ++k)
    if (sites_.place[k] && now_s - sites_.seen_s[k] > o_.site_timeout_s)
      return site_lost_reason_[k];
  return {};
}

bool Arbiter::inside(std::size_t arm, const ArmPose& p) const {
  const int a = static_cast<int>(arm);
  return o_.rig.tool_inside(a, p.position) && o_.rig.jaw_inside(a, p.grasp);
}

bool Arbiter::plausible_site(const Eigen::Vector3d& p) const { return o_.rig.reachable(p); }

void Arbiter::check_path(const std::array<ArmPath, 2>& path) const {
  if (path[0].size() != path[1].size())
    throw std::invalid_argument("guiding path: the arms have " + std::to_string(path[0].size()) +
                                " and " + std::to_string(path[1].size()) + " points");
  for (std::size_t a = 0; a < 2; ++a) {
    const ArmPath& arm = path[a];
    const std::string where = std::string(a == 0 ? "left" : "right") + " arm, point ";
    for (std::size_t i = 0; i < arm.size(); ++i) {
      const PathPoint& p = arm[i];
      if (!p.position.allFinite() || !p.orientation.coeffs().allFinite() ||
          !std::isfinite(p.grasp) || !std::isfinite(p.t))
        throw std::invalid_argument("guiding path: " + where + std::to_string(i) +
                                    " is not finite");
      if (!inside(a, pose_of(p)))
        throw std::invalid_argument("guiding path: " + where + std::to_string(i) +
                                    " is outside the rig's envelope");
      if (std::abs(p.orientation.norm() - 1.0) > 1e-3)
        throw std::invalid_argument("guiding path: " + where + std::to_string(i) +
                                    " has no unit orientation");
      if (i == 0) continue;
      const PathPoint& q = arm[i - 1];
      if (p.surgeme == q.surgeme && p.t < q.t)
        throw std::invalid_argument("guiding path: " + where + std::to_string(i) +
                                    " goes back in time");
      if ((p.position - q.position).norm() > o_.rig.path_step)
        throw std::invalid_argument("guiding path: " + where + std::to_string(i) + " is " +
                                    std::to_string((p.position - q.position).norm() * 1e3) +
                                    " mm from the point before (most " +
                                    std::to_string(o_.rig.path_step * 1e3) + " mm)");
    }
  }
}

void Arbiter::set_path(const std::array<ArmPath, 2>& path) {
  check_path(path);
  std::array<ArmPath, 2> copy = path;
  adopt_path(copy);
  ProgressModel none;  // a path set alone has no CHMM states
  adopt_progress_model(none);
}

void Arbiter::prepare_progress(ProgressModel& model, std::size_t points) const {
  prepare_progress_model(model, points, o_.forward);
}

void Arbiter::adopt_progress_model(ProgressModel& model) noexcept {
  const RealtimeSection section("arbiter");
  forward_.adopt(model);
  // The forward algorithm only with states for this path.
  const bool fits =
      forward_.has_model() && forward_.model().arms[0].back().last + 1 == path_[0].size();
  use_forward_ = o_.estimate == ProgressEstimate::kForward && fits;
  windowed_.reset(0);
}

void Arbiter::adopt_path(std::array<ArmPath, 2>& path) noexcept {
  const RealtimeSection section("arbiter");
  std::swap(path_, path);
  windowed_.reset(0);
  forward_.reset(0);
  segment_done_ = false;
  // Automated surgemes at automated_speed, unless that would take a tool along its path faster
  // than the envelope allows (a factor of 1 is the demonstrations' own speed).
  double fastest = 0;  // [m/s] along the path as demonstrated
  for (const ArmPath& arm : path_)
    for (std::size_t i = 1; i < arm.size(); ++i)
      if (arm[i].surgeme == arm[i - 1].surgeme && arm[i].t > arm[i - 1].t)
        fastest = std::max(
            fastest, (arm[i].position - arm[i - 1].position).norm() / (arm[i].t - arm[i - 1].t));
  automated_rate_ = std::isfinite(o_.automated_speed) ? std::max(1.0, o_.automated_speed) : 1.0;
  if (fastest > 0)
    automated_rate_ = std::min(automated_rate_, std::max(1.0, o_.rig.tool_speed / fastest));
}

void Arbiter::set_sites(const Sites& sites) noexcept {
  const RealtimeSection section("arbiter");
  sites_ = sites;
}

void Arbiter::set_path_sites(const std::array<Eigen::Vector3d, 2>& sites) noexcept {
  const RealtimeSection section("arbiter");
  for (std::size_t k = 0; k < 2; ++k)
    path_sites_[k] =
        plausible_site(sites[k]) ? std::optional<Eigen::Vector3d>(sites[k]) : std::nullopt;
}

std::size_t Arbiter::index(int arm) const {
  const auto a = static_cast<std::size_t>(arm);
  return machine_.mode() == Mode::kAutomated ? follow_[a] : progress().arm(a);
}

bool Arbiter::robot(const std::array<ArmPose, 2>& arms, bool valid, double time_s) {
  const RealtimeSection section("arbiter");
  if (!valid || !finite(arms[0]) || !finite(arms[1])) {
    robot_valid_ = false;  // the robot's side says so, or nonsense: held at once
    robot_time_ = time_s;
    return false;
  }
  // (How fast a tool may move is checked where the state enters, in the Raven bridge.)
  for (std::size_t a = 0; a < 2; ++a)
    if (!inside(a, arms[a])) {
      ++refusals_.robot;  // not taken: the last state ages, and goes stale
      return false;
    }
  robot_ = arms;
  robot_valid_ = true;
  robot_time_ = time_s;
  return true;
}

bool Arbiter::masters(const std::array<MasterReading, 2>& styluses, bool valid, double time_s,
                      std::string_view why) {
  const RealtimeSection section("arbiter");
  masters_why_ = valid ? std::string_view() : why;
  if (!valid || !finite(styluses[0]) || !finite(styluses[1])) {
    masters_valid_ = false;
    masters_time_ = time_s;
    return false;
  }
  for (const auto& s : styluses)
    if (!o_.rig.master.contains(s.position.x(), s.position.y(), s.position.z())) {
      ++refusals_.masters;
      return false;
    }
  styluses_ = styluses;
  masters_valid_ = true;
  masters_time_ = time_s;
  return true;
}

void Arbiter::pedals(bool takeover, bool collaborate, bool step_back, double time_s) {
  const RealtimeSection section("arbiter");
  pedals_time_ = time_s;
  takeover_ = takeover;
  collaborate_ = collaborate;
  step_back_ = step_back;
}

bool Arbiter::robot_ok(double now_s) const {
  return robot_valid_ && robot_time_ >= 0 && now_s - robot_time_ <= o_.stale_s;
}

bool Arbiter::masters_ok(double now_s) const {
  return masters_valid_ && masters_time_ >= 0 && now_s - masters_time_ <= o_.stale_s;
}

bool Arbiter::tool_near() const {
  if ((robot_[0].position - robot_[1].position).norm() < o_.safety_m) return true;
  for (std::size_t k = 0; k < 2; ++k) {
    // Where vision sees the site, else where the path is anchored (a fixed board, no camera).
    const std::optional<Eigen::Vector3d>& site = sites_.place[k] ? sites_.place[k] : path_sites_[k];
    if (site)
      for (const auto& arm : robot_)
        if ((arm.position - *site).norm() < o_.safety_m) return true;
  }
  return false;
}

std::size_t Arbiter::segment_last(std::size_t i) const {
  const ArmPath& p = path_[0];
  std::size_t j = i;
  while (j + 1 < p.size() && p[j + 1].automated && p[j + 1].surgeme == p[i].surgeme) ++j;
  return j;
}

const PathPoint* Arbiter::guide_point(int arm) const {
  const ArmPath& p = path_[static_cast<std::size_t>(arm)];
  if (p.empty()) return nullptr;
  return &p[std::min(index(arm), p.size() - 1)];
}

void Arbiter::start_automated(double) {
  // Each arm from where it is in the task, along its own path in the path's time: none is
  // taken back to the other's place, nothing already done is done again. An arm already past
  // the segment holds where it is until the other has done its part.
  segment_end_ = segment_last(progress().task());
  blend_s_ = blended_s_ = 0;
  for (std::size_t a = 0; a < 2; ++a) {
    hold_[a] = progress().arm(a) > segment_end_;
    held_[a] = robot_[a];
    follow_[a] = std::min(progress().arm(a), segment_end_);
    const PathPoint& p = path_[a][follow_[a]];
    follow_t_[a] = p.t;
    // Off the path by this much: it fades while the arm moves on, at the approach rates.
    Offset& o = offset_[a];
    o = Offset{};
    if (hold_[a]) continue;
    o.position = robot_[a].position - p.position;
    o.rotation = (robot_[a].orientation * p.orientation.conjugate()).normalized();
    o.grasp = robot_[a].grasp - p.grasp;
    const double angle = Eigen::AngleAxisd(o.rotation).angle();
    blend_s_ =
        std::max({blend_s_, o.position.norm() / o_.approach_speed,
                  std::abs(angle) / o_.approach_rotation, std::abs(o.grasp) / o_.approach_grasp});
  }
  segment_done_ = false;
}

bool Arbiter::approach(const std::array<ArmPose, 2>& goals, double dt, ArbiterCommand& c) {
  bool all = true;
  for (std::size_t a = 0; a < 2; ++a) {
    approach_[a] = toward(approach_[a], goals[a], o_.approach_speed * dt, o_.approach_rotation * dt,
                          o_.approach_grasp * dt);
    all = all && reached(approach_[a], goals[a]);
    c.targets[a] = approach_[a];
  }
  return all;
}

ArbiterCommand Arbiter::automated(double now_s) {
  const double dt = std::clamp(now_s - last_cycle_, 0.0, 0.01);
  ArbiterCommand c;
  c.kind = ArbiterCommand::Kind::kAbsolute;
  blended_s_ += dt;
  const double fade = blend_s_ > 0 ? std::clamp(1.0 - blended_s_ / blend_s_, 0.0, 1.0) : 0.0;
  bool done = fade == 0.0;
  for (std::size_t a = 0; a < 2; ++a) {
    if (hold_[a]) {
      c.targets[a] = held_[a];
      continue;
    }
    // Along the segment in the path's own time (automated_speed times faster).
    follow_t_[a] += dt * automated_rate_;
    std::size_t& i = follow_[a];
    const ArmPath& path = path_[a];
    while (i < segment_end_ && path[i + 1].t <= follow_t_[a]) ++i;
    const PathPoint& p = path[i];
    const PathPoint& q = path[std::min(i + 1, segment_end_)];
    ArmPose x = interpolate(pose_of(p), pose_of(q), fraction(follow_t_[a], p.t, q.t));
    // The offset from the path it started with, fading: position, rotation and jaw together.
    const Offset& o = offset_[a];
    x.position += fade * o.position;
    x.orientation =
        (Eigen::Quaterniond::Identity().slerp(fade, o.rotation) * x.orientation).normalized();
    x.grasp += fade * o.grasp;
    c.targets[a] = x;
    done = done && i == segment_end_;
  }
  if (done) {
    segment_done_ = true;
    progress().advance_to(segment_end_);
  }
  return c;
}

void Arbiter::step_back() {
  if (!has_path()) return;
  const ArmPath& p = path_[0];
  const std::size_t here = progress().task();
  const unsigned s = p[here].surgeme;
  std::size_t start = here;
  while (start > 0 && p[start - 1].surgeme == s) --start;
  // Back to the start of the previous surgeme (the first one restarts).
  if (start > 0) {
    const unsigned prev = p[start - 1].surgeme;
    while (start > 0 && p[start - 1].surgeme == prev) --start;
  }
  progress().reset(start);
  segment_done_ = false;
  machine_.stepped_back();
}

bool Arbiter::request(Request r, double now_s, std::string_view& why) {
  const RealtimeSection section("arbiter");
  if (machine_.mode() != Mode::kFullyManual) {
    why = "recording and replay are for FULLY_MANUAL";
    return false;
  }
  switch (r) {
    case Request::kRecordStart:
      replaying_ = false;
      recording_.clear();  // keeps the room made at construction: nothing allocated here
      recording_on_ = true;
      record_start_ = now_s;
      return true;
    case Request::kRecordStop:
      recording_on_ = false;
      return true;
    case Request::kReplay:
      if (recording_.empty()) {
        why = "nothing recorded";
        return false;
      }
      if (!robot_ok(now_s)) {
        why = "robot state stale or invalid";
        return false;
      }
      recording_on_ = false;
      replaying_ = true;
      approaching_ = true;
      approach_ = robot_;
      return true;
    case Request::kReplayStop:
      if (replaying_) {
        replaying_ = false;
        for (auto& t : teleop_) t.reset();
      }
      return true;
  }
  return false;
}

ArbiterCommand Arbiter::replay(double now_s) {
  const double dt = std::clamp(now_s - last_cycle_, 0.0, 0.01);
  ArbiterCommand c;
  c.kind = ArbiterCommand::Kind::kAbsolute;
  if (approaching_) {
    // Onto the recording's first pose from where the robot is.
    if (approach(recording_.front().second, dt, c)) {
      approaching_ = false;
      replay_start_ = now_s;
    }
    return c;
  }
  const double t = now_s - replay_start_;
  const auto after =
      std::upper_bound(recording_.begin(), recording_.end(), t,
                       [](double v, const auto& sample) { return v < sample.first; });
  if (after == recording_.end()) {
    for (std::size_t a = 0; a < 2; ++a) c.targets[a] = recording_.back().second[a];
    replaying_ = false;  // done: the surgeon's motion counts again from the next cycle
    for (auto& tl : teleop_) tl.reset();
    return c;
  }
  const auto& q = *after;
  const auto& p = after == recording_.begin() ? q : *(after - 1);
  for (std::size_t a = 0; a < 2; ++a)
    c.targets[a] = interpolate(p.second[a], q.second[a], fraction(t, p.first, q.first));
  return c;
}

ArbiterCommand Arbiter::cycle(double now_s) noexcept {
  const RealtimeSection section("arbiter");
  if (last_cycle_ < 0) last_cycle_ = now_s;
  const bool rok = robot_ok(now_s), mok = masters_ok(now_s);
  const Mode before = machine_.mode();
  if (rok && has_path() && before != Mode::kAutomated)
    progress().update(path_, {robot_[0].position, robot_[1].position},
                      {robot_[0].grasp, robot_[1].grasp}, now_s);
  const bool collaborate_edge = collaborate_ && !collaborate_was_;
  const bool step_back_edge = step_back_ && !step_back_was_;
  collaborate_was_ = collaborate_;
  step_back_was_ = step_back_;
  if (step_back_edge && machine_.collaborating() && rok) step_back();
  // A finished automated segment stays finished until the search has left it.
  if (segment_done_ && has_path() && progress().task() > segment_end_) segment_done_ = false;

  ModeInputs in;
  in.robot_ok = rok;
  in.masters_ok = mok;
  in.masters_why = masters_why_;
  in.path_ok = has_path();
  in.takeover = takeover_;
  in.collaborate = collaborate_edge;
  // The task's surgeme is where the arm behind is (an arm at rest is carried along).
  if (has_path())
    in.automated = path_[0][std::min(progress().task(), path_[0].size() - 1)].automated;
  in.segment_end = segment_done_;
  in.tool_near = rok && tool_near();
  const std::string_view pedals_gone = pedals_lost(now_s);
  in.alarm = !alarm_.empty()        ? std::string_view(alarm_)
             : !pedals_gone.empty() ? pedals_gone
                                    : site_lost(now_s);
  machine_.update(in);
  const Mode now_mode = machine_.mode();
  if (now_mode == Mode::kAutomated && (before != Mode::kAutomated || step_back_edge))
    start_automated(now_s);
  if (now_mode != Mode::kAutomated && before == Mode::kAutomated) {
    for (auto& t : teleop_) t.reset();  // the master's position now is the new reference
    // Where the robot drove each arm (a takeover mid-segment too) is where the task is.
    for (std::size_t a = 0; a < 2; ++a) progress().advance_arm(a, follow_[a]);
  }

  // Recording and replay live in FULLY_MANUAL; a takeover or a lost robot ends a replay.
  if (now_mode != Mode::kFullyManual) recording_on_ = replaying_ = false;
  if (replaying_ && (!rok || takeover_)) {
    replaying_ = false;
    for (auto& t : teleop_) t.reset();
  }
  if (recording_on_ && rok) {
    if (now_s - record_start_ > o_.max_recording_s || recording_.size() == recording_.capacity())
      recording_on_ = false;  // its time is up, or its room (never grown on the cycle)
    else
      recording_.emplace_back(now_s - record_start_, robot_);
  }

  ArbiterCommand c;
  if (!rok) {
    for (auto& t : teleop_) t.reset();
  } else if (replaying_) {
    c = replay(now_s);
  } else if (now_mode == Mode::kAutomated) {
    c = automated(now_s);
  } else if (mok) {
    c.kind = ArbiterCommand::Kind::kIncrement;
    for (std::size_t a = 0; a < 2; ++a) c.steps[a] = teleop_[a].step(styluses_[a]);
  } else {
    for (auto& t : teleop_) t.reset();
  }
  // The last word: nothing outside the envelope is ever commanded (the path, the approach and a
  // replay are inside it by construction; this holds should any of them not be).
  if (c.kind == ArbiterCommand::Kind::kAbsolute)
    for (std::size_t a = 0; a < 2; ++a)
      if (const auto& t = c.targets[a]; t && !inside(a, *t)) {
        ++refusals_.targets;
        c = ArbiterCommand{};
        break;
      }
  last_cycle_ = now_s;
  return c;
}

}  // namespace hubot::execution
