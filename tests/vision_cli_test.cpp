// Vision and calibration on the command line, end to end in simulation: the simulated endoscope
// shows a chessboard, `hubot calibrate stereo` recovers its true calibration; it shows the
// markers, `hubot vision detect` finds them where they are; `hubot calibrate hand-eye` recovers
// the true hand-eye transform from pairs; bad input exits 2 naming the file and the fault.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <regex>
#include <sstream>

#include "cli_run.hpp"
#include "hubot/core/rig_file.hpp"
#include "hubot/vision/calibration.hpp"
#include "hubot/vision/simulated_endoscope.hpp"

using ::testing::HasSubstr;
using namespace hubot::vision;

namespace {

void write(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

/// The simulated endoscope run for `seconds` with these parameters, each frame written to DIR.
std::string frames(const std::string& params, double seconds) {
  const std::string dir = temp_path("_frames");
  const std::string graph = temp_path(".yaml");
  write(graph,
        "graph: eyes\nclock: sim\nduration: " + std::to_string(seconds) +
            "\ncomponents:\n  - name: camera\n    type: sim_camera\n    params: {write_images: " +
            dir + (params.empty() ? "" : ", " + params) + "}\n");
  const Result r = run("launch " + graph);
  EXPECT_EQ(r.status, 0) << r.out;
  return dir;
}

std::string truth_files() {
  static const std::string dir = [] {
    const std::string d = temp_path("_truth");
    const Result r = run("vision simulated-endoscope -o " + d);
    EXPECT_EQ(r.status, 0) << r.out;
    return d;
  }();
  return dir;
}

TEST(CliCalibrate, StereoRecoversTheSimulatedEndoscopeFromItsChessboardViews) {
  const std::string dir =
      frames("chessboard_cols: 9, chessboard_rows: 6, square_mm: 5, views: 18", 10);
  // A view in one folder only is named and left out.
  std::filesystem::copy_file(dir + "/left/001.png", dir + "/left/999.png");
  // An image bomb among the views (a PNG whose header says 65535 x 65535) is left out, named.
  std::ifstream in(dir + "/left/001.png", std::ios::binary);
  std::string png((std::istreambuf_iterator<char>(in)), {});
  for (int i : {16, 20})
    png.replace(static_cast<std::size_t>(i), 4, std::string("\0\0\xff\xff", 4));
  for (const char* side : {"/left/", "/right/"})
    std::ofstream(dir + side + "998.png", std::ios::binary) << png;
  const std::string out = temp_path("_stereo.yaml");
  const Result r = run("calibrate stereo --board 9x6 --square-mm 5 " + dir + "/left " + dir +
                       "/right -o " + out);
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_THAT(r.out, HasSubstr("left out 999.png: no image of that name in"));
  EXPECT_THAT(
      r.out,
      HasSubstr(
          "left out 998.png: " + dir +
          "/left/998.png: an image of 65535x65535 px, more than 16384 px a side, not decoded"));
  EXPECT_THAT(r.out, HasSubstr("RMS reprojection error"));
  const StereoCalibration c = load_stereo_calibration(out), truth = simulated_stereo_calibration();
  EXPECT_LT(c.rms, 0.5);
  EXPECT_NEAR(c.left.K(0, 0), truth.left.K(0, 0), 0.01 * truth.left.K(0, 0));
  EXPECT_NEAR(c.right.K(1, 1), truth.right.K(1, 1), 0.01 * truth.right.K(1, 1));
  EXPECT_NEAR(c.baseline(), truth.baseline(), 0.01 * truth.baseline());
  // The folders given the wrong way round: refused, not a file vision detect then refuses.
  const std::string swapped = temp_path("_swapped.yaml");
  const Result sw = run("calibrate stereo --board 9x6 --square-mm 5 " + dir + "/right " + dir +
                        "/left -o " + swapped);
  EXPECT_EQ(sw.status, 2) << sw.out;
  EXPECT_THAT(sw.out, HasSubstr("are the left and right views swapped?"));
  EXPECT_FALSE(std::filesystem::exists(swapped));
  // Refused: a board given as one number, an existing output without --overwrite.
  EXPECT_EQ(run("calibrate stereo --board 9 --square-mm 5 " + dir + "/left " + dir + "/right -o " +
                temp_path(".yaml"))
                .status,
            2);
  const Result again = run("calibrate stereo --board 9x6 --square-mm 5 " + dir + "/left " + dir +
                           "/right -o " + out);
  EXPECT_EQ(again.status, 2);
  EXPECT_THAT(again.out, HasSubstr("exists; give --overwrite"));
  // Never one of its own input images, --overwrite or not (it once replaced L/001.png).
  const auto before = std::filesystem::file_size(dir + "/left/001.png");
  const Result input = run("calibrate stereo --board 9x6 --square-mm 5 " + dir + "/left " + dir +
                           "/right -o " + dir + "/left/001.png --overwrite");
  EXPECT_EQ(input.status, 2) << input.out;
  EXPECT_THAT(input.out, HasSubstr("is also an input"));
  EXPECT_EQ(std::filesystem::file_size(dir + "/left/001.png"), before);
}

TEST(CliVision, DetectPrintsEachLandmarkAndJson) {
  const std::string dir =
      frames("site2: [0.045, 0.055, -0.118], site3: [0.06, -0.035, -0.125]", 0.05);
  const std::string t = truth_files();
  const std::string pair = dir + "/left/001.png " + dir + "/right/001.png";
  const Result text = run("vision detect --stereo " + t + "/stereo.yaml " + pair + " --hand-eye " +
                          t + "/hand_eye.yaml");
  ASSERT_EQ(text.status, 0) << text.out;
  EXPECT_THAT(text.out, HasSubstr("frame: task"));
  EXPECT_THAT(text.out, HasSubstr("marker 0 (green): lost (confidence 0)"))
      << "no robot: no tools in view";
  const Result json = run("vision detect --stereo " + t + "/stereo.yaml " + pair + " --hand-eye " +
                          t + "/hand_eye.yaml --json");
  ASSERT_EQ(json.status, 0) << json.out;
  const std::regex item(
      R"re(\{"id": (\d), "position": \[([-0-9.]+), ([-0-9.]+), ([-0-9.]+)\], "confidence": ([0-9.]+)\})re");
  const Eigen::Vector3d truth[2] = {{0.045, 0.055, -0.118}, {0.06, -0.035, -0.125}};
  int seen = 0;
  for (std::sregex_iterator i(json.out.begin(), json.out.end(), item), end; i != end; ++i) {
    const int id = std::stoi((*i)[1]);
    ASSERT_TRUE(id == 2 || id == 3) << json.out;
    const Eigen::Vector3d p(std::stod((*i)[2]), std::stod((*i)[3]), std::stod((*i)[4]));
    EXPECT_LT((p - truth[id - 2]).norm(), 0.002) << json.out;
    EXPECT_GT(std::stod((*i)[5]), 0.3);
    ++seen;
  }
  EXPECT_EQ(seen, 2) << json.out;
  EXPECT_THAT(json.out, HasSubstr("{\"id\": 0, \"position\": null, \"confidence\": 0.000000}"));
  EXPECT_EQ(json.out.front(), '[');
}

TEST(CliVision, BadCalibrationsAndImagesExitTwoNamingTheFault) {
  const std::string dir = frames("", 0.05);
  const std::string t = truth_files();
  const std::string pair = dir + "/left/001.png " + dir + "/right/001.png";
  Result r = run("vision detect --stereo " + t + "/hand_eye.yaml " + pair);
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.out, HasSubstr("hand_eye.yaml: node 'image_width' is missing"));
  const std::string shape = temp_path(".yaml");
  std::ifstream in(t + "/stereo.yaml");
  std::string text((std::istreambuf_iterator<char>(in)), {});
  text.replace(text.find("rows: 3\n   cols: 3"), 18, "rows: 1\n   cols: 3");  // K1 as 1x3
  write(shape, text);
  r = run("vision detect --stereo " + shape + " " + pair);
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.out, HasSubstr("node 'K1'"));
  cv::Mat small;
  cv::resize(cv::imread(dir + "/left/001.png"), small, cv::Size(320, 240));
  cv::imwrite(dir + "/small.png", small);
  r = run("vision detect --stereo " + t + "/stereo.yaml " + dir + "/small.png " + dir +
          "/right/001.png");
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.out, HasSubstr("small.png: 320x240 px, the stereo calibration is for 640x480"));
  r = run("vision detect --stereo " + t + "/stereo.yaml " + dir + "/nothere.png " + dir +
          "/right/001.png");
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.out, HasSubstr("nothere.png"));
  // An image bomb: a small PNG whose header says 65535 x 65535 (OpenCV's own assertion, once).
  std::vector<std::uint8_t> png;
  cv::imencode(".png", small, png);
  for (int i : {16, 20}) png[i] = 0, png[i + 1] = 0, png[i + 2] = 0xFF, png[i + 3] = 0xFF;
  std::ofstream(dir + "/bomb.png", std::ios::binary)
      .write(reinterpret_cast<const char*>(png.data()), static_cast<std::streamsize>(png.size()));
  r = run("vision detect --stereo " + t + "/stereo.yaml " + dir + "/bomb.png " + dir +
          "/right/001.png");
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(
      r.out,
      HasSubstr("bomb.png: an image of 65535x65535 px, more than 16384 px a side, not decoded"));
}

TEST(CliCalibrate, HandEyeFromPairsRecoversTheTransformPastOutliers) {
  const HandEye truth = simulated_hand_eye();
  // Pairs as a bridge on `rig` records them: where it says the tool is, in the task frame
  // through the arm's base frame as that rig file has it.
  auto pairs_on = [&](const hubot::Rig& rig) {
    std::mt19937_64 rng(4);
    std::normal_distribution<double> noise(0, 0.0004);
    std::uniform_real_distribution<double> u(-0.03, 0.03);
    std::ostringstream csv;
    csv << "arm,robot_x,robot_y,robot_z,camera_x,camera_y,camera_z\n";
    for (int arm = 0; arm < 2; ++arm)
      for (int i = 0; i < 40; ++i) {
        const Eigen::Vector3d cam(u(rng), u(rng), 0.1 + u(rng));
        Eigen::Vector3d rob = rig.to_task(arm, truth.camera_to_arm[arm] * cam) +
                              Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
        if (i % 10 == 3) rob.z() += 0.01;  // a marker taken for another
        csv << arm << "," << rob.x() << "," << rob.y() << "," << rob.z() << "," << cam.x() << ","
            << cam.y() << "," << cam.z() << "\n";
      }
    return csv.str();
  };
  const std::string pairs = temp_path(".csv"), out = temp_path("_he.yaml");
  write(pairs, pairs_on(hubot::simulated_rig()));
  const Result r = run("calibrate hand-eye --pairs " + pairs + " -o " + out);
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_THAT(r.out, HasSubstr("left arm: 36 of 40 pairs kept (4 outliers), residual RMS"));
  const HandEye h = load_hand_eye(out);
  for (int arm = 0; arm < 2; ++arm) {
    EXPECT_LT((h.camera_to_arm[arm].translation() - truth.camera_to_arm[arm].translation()).norm(),
              0.0005);
    EXPECT_LT(Eigen::AngleAxisd(h.camera_to_arm[arm].linear().transpose() *
                                truth.camera_to_arm[arm].linear())
                  .angle(),
              0.01);
    EXPECT_LT(h.residual_rms[arm], 0.001);
  }
  EXPECT_THAT(r.out, HasSubstr("on the rig 'sim_raven' (at most 5 mm, 3 deg)"));
  EXPECT_THAT(
      r.out,
      HasSubstr("the green base the fits measure (rig file, arms.green.base):\n  rotation: [-0.0"));
  // A rig file whose green arm is 2 cm off, recorded through and calibrated with: the two fits
  // disagree; the file is written, the exit says vision will refuse it, and the green base
  // printed is the robot's true one.
  hubot::Rig off = hubot::simulated_rig();
  off.name = "off";
  off.arms[1].base.translation() += Eigen::Vector3d(0, 0.02, 0);
  const std::string rig_file = temp_path("_rig.yaml"), off_pairs = temp_path("_off.csv");
  write(rig_file, hubot::rig_text(off));
  write(off_pairs, pairs_on(off));
  const Result o = run("calibrate hand-eye --pairs " + off_pairs + " --rig " + rig_file + " -o " +
                       temp_path("_he.yaml"));
  EXPECT_EQ(o.status, 1) << o.out;
  EXPECT_THAT(o.out, HasSubstr("vision refuses this hand-eye file on the rig 'off' until the rig "
                               "file's green base is the one above"));
  EXPECT_THAT(o.out, HasSubstr("apart on the rig 'off'"));
  Eigen::Vector3d measured = Eigen::Vector3d::Constant(NAN);
  const auto at = o.out.find("  translation: [");
  ASSERT_NE(at, std::string::npos) << o.out;
  ASSERT_EQ(std::sscanf(o.out.c_str() + at, "  translation: [%lf, %lf, %lf]", &measured.x(),
                        &measured.y(), &measured.z()),
            3);
  EXPECT_LT((measured - hubot::simulated_rig().arms[1].base.translation()).norm(), 0.003)
      << "the true green base, within the fits' noise";
  // Bad pairs files.
  write(pairs, "arm,robot_x,robot_y,camera_x,camera_y,camera_z\n0,1,2,3,4,5\n");
  Result bad = run("calibrate hand-eye --pairs " + pairs + " -o " + temp_path(".yaml"));
  EXPECT_EQ(bad.status, 2);
  EXPECT_THAT(bad.out, HasSubstr("line 1: no column 'robot_z'"));
  write(pairs, "arm,robot_x,robot_y,robot_z,camera_x,camera_y,camera_z\n0,30,40,-80,1,2,100\n");
  bad = run("calibrate hand-eye --pairs " + pairs + " -o " + temp_path(".yaml"));
  EXPECT_EQ(bad.status, 2);
  EXPECT_THAT(bad.out, HasSubstr("line 2: a position over 2 m away: is it in millimetres?"));
  write(pairs, "arm,robot_x,robot_y,robot_z,camera_x,camera_y,camera_z\n2,0,0,0,0,0,0.1\n");
  bad = run("calibrate hand-eye --pairs " + pairs + " -o " + temp_path(".yaml"));
  EXPECT_THAT(bad.out, HasSubstr("line 2, column 'arm': 0 (left) or 1 (right)"));
  EXPECT_EQ(run("calibrate hand-eye -o " + temp_path(".yaml")).status, 2);
}

TEST(CliVision, TheShippedSimulatedEndoscopeFilesAreItsTruth) {
  const std::string dir = std::string(HUBOT_LAUNCH_CONFIGS) + "/sim_endoscope";
  const StereoCalibration c = load_stereo_calibration(dir + "/stereo.yaml"),
                          t = simulated_stereo_calibration();
  EXPECT_TRUE(c.left.K.isApprox(t.left.K) && c.right.K.isApprox(t.right.K) &&
              c.left.D.isApprox(t.left.D) && c.right.D.isApprox(t.right.D) && c.R.isApprox(t.R) &&
              c.T.isApprox(t.T));
  const HandEye h = load_hand_eye(dir + "/hand_eye.yaml"), th = simulated_hand_eye();
  for (int arm = 0; arm < 2; ++arm)
    EXPECT_TRUE(h.camera_to_arm[arm].matrix().isApprox(th.camera_to_arm[arm].matrix()));
}

TEST(CliCalibrate, HandEyeFromARecordingOfTheSimulatedRigRecoversTheTrueTransform) {
  // The simulated surgeon does the task, vision without a hand-eye file (the camera frame).
  const std::string rec = temp_path(".mcap"), out = temp_path("_he.yaml");
  Result r = run("launch " + std::string(HUBOT_LAUNCH_CONFIGS) +
                 "/sim_peg_transfer.yaml --arg model="
                 " --arg hubot=false --arg hand_eye= --arg record=" +
                 rec);
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_THAT(r.out, HasSubstr("landmarks refused (not in the task frame)"))
      << "the arbiter and learner do not use them";
  r = run("calibrate hand-eye --recording " + rec + " -o " + out);
  ASSERT_EQ(r.status, 0) << r.out;
  const HandEye h = load_hand_eye(out), truth = simulated_hand_eye();
  for (int arm = 0; arm < 2; ++arm) {
    EXPECT_GE(h.pairs[arm], 50);
    EXPECT_LT((h.camera_to_arm[arm].translation() - truth.camera_to_arm[arm].translation()).norm(),
              0.001)
        << arm;
    EXPECT_LT(Eigen::AngleAxisd(h.camera_to_arm[arm].linear().transpose() *
                                truth.camera_to_arm[arm].linear())
                  .angle(),
              0.005)
        << arm;
    EXPECT_LT(h.residual_rms[arm], 0.001);
  }
  // Such a recording makes no demonstration: its landmarks are not in the task frame.
  r = run("bag export " + rec + " --demo " + temp_path(".csv"));
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.out, HasSubstr("landmarks in frame 'left_camera', not the task frame ('task')"));
  // And a recording calibrated already (robot-frame landmarks) makes no hand-eye calibration.
  const std::string rec2 = temp_path(".mcap");
  ASSERT_EQ(run("launch " + std::string(HUBOT_LAUNCH_CONFIGS) +
                "/sim_peg_transfer.yaml --arg model="
                " --arg hubot=false --duration 1 --arg stop_when_done=false --arg record=" +
                rec2)
                .status,
            1);
  r = run("calibrate hand-eye --recording " + rec2 + " -o " + temp_path(".yaml"));
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.out, HasSubstr("its landmarks are in 'task', not 'left_camera'"));
}

}  // namespace
