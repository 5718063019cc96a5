#include "hubot/study/population.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <stdexcept>

namespace hubot::study {
namespace {

/// Fitted to the first manual peg transfer's mean time (docs/study.md, "Calibration").
constexpr double kFittedPace = 1.75;

/// A log-normal factor of median 1 and coefficient of variation cv.
double factor(std::mt19937_64& rng, double cv) {
  if (!(cv > 0)) return 1.0;
  std::normal_distribution<double> n(0.0, std::sqrt(std::log(1.0 + cv * cv)));
  return std::exp(n(rng));
}

/// k of n indices, chosen by a seeded shuffle.
std::vector<bool> choose(std::uint64_t seed, int n, int k) {
  std::vector<int> order(static_cast<std::size_t>(n));
  std::iota(order.begin(), order.end(), 0);
  std::mt19937_64 rng(seed);
  std::shuffle(order.begin(), order.end(), rng);
  std::vector<bool> chosen(static_cast<std::size_t>(n), false);
  for (int i = 0; i < std::min(k, n); ++i)
    chosen[static_cast<std::size_t>(order[static_cast<std::size_t>(i)])] = true;
  return chosen;
}

}  // namespace

Population Population::calibrated() {
  // Priors from the literature on each mechanism (docs/study.md gives the sources and ranges);
  // then one pace factor on the novices' pauses and Fitts slope, and the study's teleoperation
  // scale (sim_study.yaml), fitted to the paper's first manual peg transfer.
  Population p;
  OperatorParams& n = p.novice;
  n.fitts_a = 0.30;
  n.fitts_b = 0.30;
  n.motor_noise = 0.06;
  n.depth_factor = 2.5;
  n.depth_perception = 0.003;
  n.feedback = 0.30;
  n.plan_pause = 1.0;
  n.search_pause = 3.0;
  n.jaw_time = 0.6;
  n.clutch_at = 0.7;
  n.clutch_pause = 0.8;
  n.practice = 0.25;
  OperatorParams& e = p.experienced;
  e = n;
  e.experienced = true;
  e.fitts_a = 0.2;
  e.fitts_b = 0.15;
  e.motor_noise = 0.04;
  e.depth_factor = 2.0;
  e.depth_perception = 0.0015;
  e.feedback = 0.25;
  e.plan_pause = 0.4;
  e.search_pause = 1.0;
  e.jaw_time = 0.3;
  e.clutch_at = 0.8;
  e.clutch_pause = 0.3;
  e.practice = 0.1;
  const double pace = kFittedPace;
  for (OperatorParams* q : {&n}) {
    q->fitts_b *= pace;
    q->plan_pause *= pace;
    q->search_pause *= pace;
    q->clutch_pause *= pace;
  }
  return p;
}

OperatorParams Population::demonstrator() {
  // As fast as the generated demonstrations (about 17 s for the peg transfer), at the rig's
  // default teleoperation scale (0.3): hardly a pause, quick clutching, a fast hand.
  OperatorParams d;
  d.experienced = true;
  d.fitts_a = 0.1;
  d.fitts_b = 0.08;
  d.motor_noise = 0.03;
  d.depth_factor = 1.5;
  d.depth_perception = 0.001;
  d.feedback = 0.12;
  d.plan_pause = 0.05;
  d.search_pause = 0.15;
  d.jaw_time = 0.2;
  d.clutch_at = 0.85;
  d.clutch_pause = 0.1;
  d.hand_speed = 0.5;
  d.practice = 0.0;
  return d;
}

std::vector<Subject> draw_subjects(const Population& population, std::uint64_t seed, int count,
                                   int experienced, int myomectomy) {
  if (count < 1) throw std::invalid_argument("a study needs at least one subject");
  if (experienced < 0 || experienced > count || myomectomy < 0 || myomectomy > count)
    throw std::invalid_argument(
        "experienced and myomectomy subjects must be between 0 and the number of subjects");
  // Who is a surgeon and who goes on to the myomectomy: seeded, independent of the parameters.
  const std::vector<bool> surgeon = choose(seed ^ 0x5eedULL, count, experienced);
  const std::vector<bool> second = choose(seed ^ 0x3a7aULL, count, myomectomy);
  std::vector<Subject> out;
  for (int i = 0; i < count; ++i) {
    Subject s;
    s.id = i + 1;
    s.experienced = surgeon[static_cast<std::size_t>(i)];
    s.myomectomy = second[static_cast<std::size_t>(i)];
    s.params = s.experienced ? population.experienced : population.novice;
    std::mt19937_64 rng(seed * 1000003ULL + static_cast<std::uint64_t>(i));
    const double pace = factor(rng, population.pace_spread);
    const double cv = population.parameter_spread;
    OperatorParams& q = s.params;
    q.fitts_a *= factor(rng, cv);
    q.fitts_b *= pace * factor(rng, cv);
    q.plan_pause *= pace * factor(rng, cv);
    q.search_pause *= pace * factor(rng, cv);
    q.clutch_pause *= pace * factor(rng, cv);
    q.feedback *= factor(rng, cv);
    q.jaw_time *= factor(rng, cv);
    q.motor_noise *= factor(rng, cv);
    q.depth_perception *= factor(rng, cv);
    q.depth_factor = 1.0 + (q.depth_factor - 1.0) * factor(rng, cv);
    q.clutch_at = std::clamp(q.clutch_at * factor(rng, cv / 2), 0.4, 0.95);
    q.practice *= factor(rng, cv);
    out.push_back(s);
  }
  return out;
}

int experienced_of(int count) { return static_cast<int>(std::lround(3.0 * count / 20.0)); }
int myomectomy_of(int count) { return static_cast<int>(std::lround(13.0 * count / 20.0)); }

std::string task_name(Task t) { return t == Task::kPegTransfer ? "peg_transfer" : "myomectomy"; }

std::vector<Trial> protocol(const std::vector<Subject>& subjects, Design design) {
  std::vector<Trial> out;
  for (std::size_t i = 0; i < subjects.size(); ++i) {
    const Subject& s = subjects[i];
    // Between groups: subjects alternate between the groups in the order they come.
    const bool hubot_group = i % 2 == 1;
    for (int n = 1; n <= 4; ++n)
      out.push_back(
          {s.id, Task::kPegTransfer, n, design == Design::kWithin ? n % 2 == 0 : hubot_group});
    if (s.myomectomy)
      for (int n = 1; n <= 2; ++n)
        out.push_back(
            {s.id, Task::kMyomectomy, n, design == Design::kWithin ? n == 2 : hubot_group});
  }
  return out;
}

}  // namespace hubot::study
