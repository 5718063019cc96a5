#include "hubot/study/scripts.hpp"

#include "hubot/learning/generator.hpp"

namespace hubot::study {

namespace {

using learning::kJawClosed;
using learning::kJawOpen;
constexpr int L = 0, R = 1;
// Widths, as a person aims: 20 mm to get above something, 10 mm to lift clear of it (the 30 mm
// above it, give or take 5 mm), 4 mm where jaws take or leave an object, or a tool follows a line.
constexpr double coarse = 0.02, clear = 0.01, fine = 0.004;

Step move(int arm, const Eigen::Vector3d& p, double w, const char* name) {
  Step s;
  s.kind = Step::Kind::kMove;
  s.arm = arm;
  s.target = p;
  s.width = w;
  s.name = name;
  return s;
}

Step jaws(Step::Kind k, int arm, const Eigen::Vector3d& p, double jaw, const char* name,
          bool search = true) {
  Step s;
  s.kind = k;
  s.arm = arm;
  s.target = p;
  s.width = fine;
  s.jaw = jaw;
  s.reopen = kJawOpen;
  s.search = search;
  s.name = name;
  return s;
}

/// A request made on the console (recording, replay).
Step console(Step::Kind k, const char* name) {
  Step s;
  s.kind = k;
  s.name = name;
  return s;
}

}  // namespace

std::vector<Step> peg_transfer_script(const Eigen::Vector3d& site2, const Eigen::Vector3d& site3) {
  const learning::PegTransferPlaces at = learning::peg_transfer_places(site2, site3);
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

std::vector<Step> myomectomy_script(const Eigen::Vector3d& site2, const Eigen::Vector3d& site3,
                                    bool replay) {
  const learning::MyomectomyPlaces at = learning::myomectomy_places(site2, site3);
  std::vector<Step> s = {
      jaws(Step::Kind::kGrasp, R, at.home_right, kJawClosed, "right takes the laser fibre", false),
      move(L, at.above_organ, coarse, "left above the organ"),
      move(L, at.organ, fine, "left onto the organ"),
      jaws(Step::Kind::kGrasp, L, at.organ, kJawClosed, "left grasps the organ"),
      move(L, at.organ_aside, clear, "left moves the organ aside"),
      jaws(Step::Kind::kRelease, L, at.organ_aside, kJawOpen, "left lets go of it"),
      move(L, at.above_aside, clear, "left lifts clear"),
      move(L, at.home_left, coarse, "left withdraws"),
      move(R, at.above_incision, coarse, "right above the incision"),
  };
  if (replay) {
    // The first pass by hand, recorded with the way back to its start; the arbiter replays it.
    s.push_back(move(R, at.incision_start, fine, "right to the start of the incision"));
    s.push_back(console(Step::Kind::kRecordStart, "records the pass"));
    s.push_back(move(R, at.incision_end, fine, "right draws the laser along the incision"));
    s.push_back(move(R, at.above_incision_end, clear, "right lifts the fibre off"));
    s.push_back(move(R, at.above_incision, coarse, "right back over the start"));
    s.push_back(move(R, at.incision_start, fine, "right to the start of the incision"));
    s.push_back(console(Step::Kind::kRecordStop, "keeps the recording"));
    for (int pass = 1; pass < learning::kLaserPasses; ++pass)
      s.push_back(console(Step::Kind::kReplay, "replays the pass"));
    s.push_back(move(R, at.above_incision, clear, "right lifts the fibre off"));
  } else {
    for (int pass = 0; pass < learning::kLaserPasses; ++pass) {
      s.push_back(move(R, at.incision_start, fine, "right to the start of the incision"));
      s.push_back(move(R, at.incision_end, fine, "right draws the laser along the incision"));
      s.push_back(move(R, at.above_incision_end, clear, "right lifts the fibre off"));
      if (pass + 1 < learning::kLaserPasses)
        s.push_back(move(R, at.above_incision, coarse, "right back over the start"));
    }
  }
  for (const Step& x : {
           move(R, at.fibre_rest, coarse, "right takes the fibre to its rest"),
           jaws(Step::Kind::kRelease, R, at.fibre_rest, kJawOpen, "right sets the fibre down",
                false),
           move(L, at.over_uterus, coarse, "left over the uterus"),
           move(L, at.above_flap, coarse, "left above the cut tissue"),
           move(L, at.flap, fine, "left onto the cut tissue"),
           jaws(Step::Kind::kGrasp, L, at.flap, kJawClosed, "left grasps the cut tissue"),
           move(L, at.flap_lifted, fine, "left lifts the tissue"),
           move(R, at.above_fibroid, coarse, "right above the fibroid"),
           move(R, at.fibroid, fine, "right onto the fibroid"),
           jaws(Step::Kind::kGrasp, R, at.fibroid, kJawClosed, "right grasps the fibroid"),
           move(R, at.fibroid_out, clear, "right lifts the fibroid out"),
           move(R, at.tray, coarse, "right carries it to the tray"),
           jaws(Step::Kind::kRelease, R, at.tray, kJawOpen, "right drops it in the tray", false),
           move(L, at.flap, fine, "left lays the tissue back"),
           jaws(Step::Kind::kRelease, L, at.flap, kJawOpen, "left lets go of the tissue"),
           move(L, at.above_flap, clear, "left lifts clear"),
           move(L, at.withdrawn_left, coarse, "left withdraws"),
           move(R, at.home_right, coarse, "right goes home"),
       })
    s.push_back(x);
  return s;
}

}  // namespace hubot::study
