#include "scripts.hpp"

#include "hubot/learning/generator.hpp"

namespace hubot::components {

using study::Step;

std::vector<Step> peg_transfer_script(const Eigen::Vector3d& site2, const Eigen::Vector3d& site3) {
  using learning::kJawClosed;
  using learning::kJawOpen;
  const learning::PegTransferPlaces at = learning::peg_transfer_places(site2, site3);
  constexpr int L = 0, R = 1;
  // Widths: 20 mm to get above something, 6 mm to lift clear of it (a clear 27 mm or more above,
  // beyond the 20 mm + 5 mm at which the task's segmentation leaves a tool-tissue surgeme), 4 mm
  // where jaws take or leave an object.
  constexpr double coarse = 0.02, clear = 0.006, fine = 0.004;
  auto move = [](int arm, const Eigen::Vector3d& p, double w, const char* name) {
    Step s;
    s.kind = Step::Kind::kMove;
    s.arm = arm;
    s.target = p;
    s.width = w;
    s.name = name;
    return s;
  };
  auto jaws = [](Step::Kind k, int arm, const Eigen::Vector3d& p, double jaw, const char* name) {
    Step s;
    s.kind = k;
    s.arm = arm;
    s.target = p;
    s.width = fine;
    s.jaw = jaw;
    s.reopen = kJawOpen;
    s.search = true;
    s.name = name;
    return s;
  };
  return {
      move(L, at.above_pick, coarse, "left above the object"),
      move(L, at.pick, fine, "left onto the object"),
      jaws(Step::Kind::kGrasp, L, at.pick, kJawClosed, "left grasps the object"),
      move(L, at.above_pick, clear, "left lifts it"),
      move(L, at.handover_left, fine, "left carries it to the hand-over"),
      move(R, at.handover_right, fine, "right comes to the hand-over"),
      jaws(Step::Kind::kGrasp, R, at.handover_right, kJawClosed, "right takes it"),
      jaws(Step::Kind::kRelease, L, at.handover_left, kJawOpen, "left lets go"),
      move(L, at.retreat_left, coarse, "left moves away"),
      move(R, at.retreat_right, coarse, "right moves away with it"),
      move(R, at.above_place, coarse, "right above site 3"),
      move(R, at.place, fine, "right onto site 3"),
      jaws(Step::Kind::kRelease, R, at.place, kJawOpen, "right releases it"),
      move(R, at.above_place, clear, "right lifts away"),
      move(R, at.home_right, coarse, "right goes home"),
      move(L, at.home_left, coarse, "left goes home"),
  };
}

}  // namespace hubot::components
