// The hubot command line's wiring (command_line.hpp): files — learning, paths, demonstrations, the
// study, trials, recordings, vision and calibration.
#include "command_line.hpp"

namespace hubot::cli {

void CommandLine::add_learning_commands() {
  // learn, path, demo
  auto* learn_cmd = app.add_subcommand("learn", "Learn a task model from demonstrations");
  learn_cmd->add_option("DEMO", demo_files, "demonstrations: CSV files or MCAP recordings")
      ->required();
  learn_cmd->add_option("-o,--output", model_out, "the task model file to write (YAML)")
      ->required();
  learn_cmd->add_option("--safety-mm", safety_mm, "safety distance [mm]")
      ->check(finite(0, 1000, "mm"));
  learn_cmd->add_option("--hysteresis-mm", hysteresis_mm, "hysteresis [mm]")
      ->check(finite(0, 1000, "mm", true));
  learn_cmd->add_option("--states", states_range, "range of CHMM state counts, MIN..MAX");
  learn_cmd->add_flag("--overwrite", overwrite, "replace the output file if it exists");
  rig_option(learn_cmd);
  learn_cmd->callback([=, this] {
    with_rig([=, this](const Rig& rig) {
      return learn(demo_files, model_out, safety_mm, hysteresis_mm, states_range, overwrite, rig);
    });
  });

  auto* path = app.add_subcommand("path", "Guiding paths of a task model");
  path->require_subcommand(1);
  auto* path_export_cmd = path->add_subcommand("export", "Write the guiding path as CSV");
  path_export_cmd->add_option("TASK", model_in, "task model file")->required();
  path_export_cmd->add_option("--landmarks", landmarks_in,
                              "YAML with lm2: [x, y, z] and lm3: [x, y, z] [m]");
  path_export_cmd->add_option("-o,--output", path_out, "CSV file to write")->required();
  path_export_cmd->add_flag("--overwrite", overwrite, "replace the output file if it exists");
  rig_option(path_export_cmd);
  path_export_cmd->callback([=, this] {
    with_rig([=, this](const Rig& rig) {
      return path_export(model_in, landmarks_in, path_out, overwrite, rig);
    });
  });

  auto* demo = app.add_subcommand("demo", "Synthetic demonstrations");
  demo->require_subcommand(1);
  auto* demo_gen = demo->add_subcommand(
      "generate", "Write generated demonstrations (peg transfer, myomectomy) as CSV");
  demo_gen->add_option("--count", demo_count, "how many")->check(CLI::Range(1, 1000));
  demo_gen->add_option("--seed", demo_seed, "seed of the first; the others follow")->check(kDigits);
  demo_gen->add_option("-o,--output", demo_dir, "folder to write into")->required();
  demo_gen->add_flag("--overwrite", overwrite, "replace demonstration files that exist");
  demo_gen->add_flag("--fixed-board", fixed_board,
                     "every demonstration on the same board: the sites where they nominally are");
  demo_gen->add_option("--task", demo_task, "peg_transfer, or myomectomy (the paper's second task)")
      ->check(CLI::IsMember({"peg_transfer", "myomectomy"}));
  demo_gen
      ->add_option("--slower", demo_slower,
                   "every phase this many times as long (1: a peg transfer of ~17 s)")
      ->check(finite(0.2, 50, ""));
  demo_gen->callback([=, this] {
    status = demo_generate(demo_count, demo_seed, demo_dir, overwrite, fixed_board, demo_task,
                           demo_slower);
  });
}

void CommandLine::add_study_commands() {
  // study
  auto* study = app.add_subcommand("study", "The paper's user study, simulated (docs/study.md)");
  study->require_subcommand(1);
  auto* study_run_cmd = study->add_subcommand(
      "run", "Run the simulated user study and write its tables, figures and report");
  study_run_cmd
      ->add_option("-o,--output", study_o.out,
                   "the study's folder (trials.csv, summary.json, report.md, figures/)")
      ->required();
  study_run_cmd->add_option("--subjects", study_o.subjects, "subjects (the paper: 20)")
      ->check(CLI::Range(1, 1000));
  study_run_cmd
      ->add_option("--seed", study_o.seed, "the study's seed: the same seed gives the same numbers")
      ->check(kDigits);
  study_run_cmd->add_option("--jobs", study_o.jobs, "trials run at once (default: one per core)")
      ->check(CLI::Range(1, 64));
  study_run_cmd
      ->add_option("--design", study_o.design,
                   "within: the paper's protocol; between: half manual, half Hubot")
      ->check(CLI::IsMember({"within", "between"}));
  study_run_cmd
      ->add_option("--automated-speed", study_o.automated_speed,
                   "automated surgemes this many times faster than demonstrated (1: the paper's; "
                   "the envelope caps it)")
      ->check(CLI::Range(1.0, 10.0));
  study_run_cmd
      ->add_option("--progress", study_o.progress,
                   "where the task is: windowed (the paper's search per arm) or forward (the "
                   "forward algorithm over the CHMM states)")
      ->check(CLI::IsMember({"windowed", "forward"}));
  study_run_cmd->add_option("--graph", study_o.graph,
                            "the trial graph (default: launch_configs/sim_study.yaml)");
  study_run_cmd->add_flag("--overwrite", study_o.overwrite, "replace an existing study folder");
  study_run_cmd->add_flag("!--no-figures", study_o.figures, "do not draw the figures");
  study_run_cmd->callback([=, this] { status = study_run(study_o); });
}

void CommandLine::add_trial_commands() {
  // trial
  auto* trial = app.add_subcommand("trial", "Simulated trials");
  trial->require_subcommand(1);
  auto* trial_cmp = trial->add_subcommand(
      "compare", "The measures of trial reports side by side (sim_operator's report)");
  trial_cmp->add_option("REPORTS", trial_reports, "trial report files (YAML)")->required();
  trial_cmp->callback([=, this] { status = trial_compare(trial_reports); });
  auto* trial_prog = trial->add_subcommand("progress",
                                           "Both estimators of task progress on recorded fully "
                                           "manual trials, against their offline alignment");
  trial_prog->add_option("--model", progress_model, "the task model file")->required();
  trial_prog
      ->add_option("RECORDINGS", progress_recordings,
                   "recorded fully manual trials (MCAP, with the robot and landmarks)")
      ->required();
  rig_option(trial_prog);
  trial_prog->callback([=, this] {
    with_rig([=, this](const Rig& rig) {
      return trial_progress(progress_model, progress_recordings, rig);
    });
  });
}

void CommandLine::add_bag_commands() {
  // bag
  auto* bag = app.add_subcommand("bag", "MCAP recordings");
  bag->require_subcommand(1);
  bo.domain = default_domain();
  auto* bag_rec = bag->add_subcommand("record", "Record topics of a DDS domain into MCAP");
  bag_rec->add_option("TOPICS", bo.topics, "topics to record");
  bag_rec->add_flag("-a,--all", bo.all, "record every topic");
  bag_rec->add_option("-e,--regex", bo.regex, "record the topics whose name matches");
  bag_rec->add_option("-x,--exclude", bo.exclude, "never record the topics whose name matches");
  bag_rec->add_option("-o,--output", bo.output, "MCAP file to write")->required();
  bag_rec->add_option("--compression", bo.compression, "zstd, lz4 or none")->default_val("zstd");
  bag_rec->add_flag(
      "--overwrite", bo.overwrite,
      "replace the output file if it exists (the old one stays until the new one is complete)");
  auto* rec_dur =
      bag_rec->add_option("--duration", rec_duration, "stop after S seconds")->check(kSeconds);
  bag_rec->add_option("--split-size", bo.split_size_mb, "new file every N MB")
      ->check(finite(0, 1e9, "MB", true));
  bag_rec->add_option("--split-duration", bo.split_duration_s, "new file every S seconds")
      ->check(kSecondsOrZero);
  bag_rec->add_option("--domain", bo.domain, "DDS domain id (default $HUBOT_DOMAIN or 0)")
      ->check(CLI::Range(0, 232));
  add_security(bag_rec, bo.security);
  bag_rec->callback([=, this] {
    if (rec_dur->count()) bo.duration_s = rec_duration;
    status = bag_record(bo);
  });
  auto* bag_info_cmd =
      bag->add_subcommand("info", "Topics, counts, rates, times and losses of a recording");
  bag_info_cmd->add_option("FILE", bag_file)->required();
  bag_info_cmd->callback([=, this] { status = bag_info(bag_file); });
  auto* bag_recover_cmd =
      bag->add_subcommand("recover", "Rebuild a complete file from a damaged recording");
  bag_recover_cmd->add_option("IN", bag_file)->required();
  bag_recover_cmd->add_option("-o,--output", bag_out, "the complete MCAP file to write")
      ->required();
  bag_recover_cmd->add_flag("--overwrite", overwrite, "replace the output file if it exists");
  bag_recover_cmd->callback([=, this] { status = bag_recover(bag_file, bag_out, overwrite); });
  auto* bag_migrate_cmd = bag->add_subcommand(
      "migrate", "Rewrite a recording of an older Hubot with this build's message definitions");
  bag_migrate_cmd->add_option("IN", bag_file)->required();
  bag_migrate_cmd->add_option("-o,--output", bag_out, "the MCAP file to write")->required();
  bag_migrate_cmd->add_flag("--overwrite", overwrite, "replace the output file if it exists");
  bag_migrate_cmd->callback([=, this] { status = bag_migrate(bag_file, bag_out, overwrite); });

  po.domain = default_domain();
  auto* bag_play_cmd = bag->add_subcommand("play", "Replay a recording onto a DDS domain");
  bag_play_cmd->add_option("FILE", po.file)->required();
  bag_play_cmd->add_option("-r,--rate", po.rate, "playback speed")
      ->check(CLI::Range(0.001, 1000.0));
  bag_play_cmd->add_option("--start-offset", po.start_offset_s, "skip the first S seconds")
      ->check(kSecondsOrZero);
  bag_play_cmd->add_flag("-l,--loop", po.loop, "start again at the end (Ctrl-C to stop)");
  bag_play_cmd->add_option("--topics", po.topics, "replay only these topics");
  bag_play_cmd->add_option("--remap", po.remap,
                           "publish a topic under another name: recorded:=new");
  bag_play_cmd->add_option("--domain", po.domain, "DDS domain id (default $HUBOT_DOMAIN or 0)")
      ->check(CLI::Range(0, 232));
  add_security(bag_play_cmd, po.security);
  bag_play_cmd->callback([=, this] { status = bag_play(po); });

  auto* bag_export_cmd = bag->add_subcommand(
      "export", "Write a recording as CSV: one file per topic, or a demonstration");
  bag_export_cmd->add_option("FILE", bag_file)->required();
  auto* csv_opt = bag_export_cmd->add_option("--csv", csv_dir,
                                             "folder: one CSV per topic, flattened field names");
  auto* demo_opt =
      bag_export_cmd->add_option("--demo", demo_out, "the demonstration CSV of the learning phase");
  csv_opt->excludes(demo_opt);
  bag_export_cmd->add_option("--rate", demo_rate, "demonstration sampling rate [Hz]")
      ->check(CLI::Range(1.0, 1000.0));
  bag_export_cmd->add_option("--robot-topic", demo_topics.robot, "RobotState topic")
      ->default_val(demo_topics.robot);
  bag_export_cmd->add_option("--landmarks-topic", demo_topics.landmarks, "Landmarks topic")
      ->default_val(demo_topics.landmarks);
  bag_export_cmd->add_flag("--overwrite", overwrite, "replace output files that exist");
  rig_option(bag_export_cmd);
  bag_export_cmd->callback([=, this] {
    if (csv_opt->count())
      status = bag_export_csv(bag_file, csv_dir, overwrite);
    else if (demo_opt->count())
      with_rig([=, this](const Rig& rig) {
        return bag_export_demo(bag_file, demo_topics, demo_rate, demo_out, overwrite, rig);
      });
    else {
      std::cerr << "hubot bag export: give --csv DIR or --demo FILE.csv\n";
      status = 2;
    }
  });
}

void CommandLine::add_vision_commands() {
  // vision, calibrate
  auto* vision = app.add_subcommand("vision", "The stereo endoscope's markers, on files");
  vision->require_subcommand(1);
  auto* detect = vision->add_subcommand("detect", "Print the landmarks found in a stereo pair");
  detect->add_option("--stereo", stereo_file, "the stereo calibration (OpenCV FileStorage YAML)")
      ->required();
  detect->add_option("LEFT", left_img, "left image")->required();
  detect->add_option("RIGHT", right_img, "right image")->required();
  detect->add_option("--hand-eye", hand_eye_file,
                     "hand-eye file: landmarks in the task frame (else the left camera frame)");
  detect->add_flag("--json", json, "one JSON array of {id, position, confidence}");
  rig_option(detect);
  detect->callback([=, this] {
    with_rig([=, this](const Rig& rig) {
      return vision_detect(stereo_file, left_img, right_img, hand_eye_file, json, rig);
    });
  });
  auto* sim_endo = vision->add_subcommand("simulated-endoscope",
                                          "Write the simulated endoscope's true calibration files");
  sim_endo->add_option("-o,--output", sim_dir, "folder for stereo.yaml and hand_eye.yaml")
      ->required();
  sim_endo->add_flag("--overwrite", overwrite, "replace files that exist");
  sim_endo->callback([=, this] { status = vision_simulated_endoscope(sim_dir, overwrite); });

  auto* calibrate = app.add_subcommand("calibrate", "Stereo and hand-eye calibration");
  calibrate->require_subcommand(1);
  auto* cal_stereo =
      calibrate->add_subcommand("stereo", "Calibrate the stereo endoscope from chessboard views");
  cal_stereo->add_option("--board", board, "inner corners, COLSxROWS (e.g. 9x6)")->required();
  cal_stereo->add_option("--square-mm", square_mm, "square side [mm]")->required();
  cal_stereo->add_option("LEFT_DIR", left_dir, "left images")->required();
  cal_stereo->add_option("RIGHT_DIR", right_dir, "right images (the same file names)")->required();
  cal_stereo->add_option("-o,--output", cal_out, "calibration file to write")->required();
  cal_stereo->add_flag("--overwrite", overwrite, "replace the output file if it exists");
  cal_stereo->callback([=, this] {
    status = calibrate_stereo_cmd(board, square_mm, left_dir, right_dir, cal_out, overwrite);
  });
  auto* cal_he = calibrate->add_subcommand(
      "hand-eye", "The camera to each arm's base frame, from tool positions and tool markers");
  auto* pairs_opt = cal_he->add_option(
      "--pairs", pairs_csv,
      "CSV: arm,robot_x,robot_y,robot_z (task frame),camera_x,camera_y,camera_z (left camera) [m]");
  auto* rec_opt =
      cal_he->add_option("--recording", he_recording,
                         "MCAP with robot/measured_cp and vision/landmarks (left camera frame)");
  pairs_opt->excludes(rec_opt);
  cal_he->add_option("-o,--output", cal_out, "hand-eye file to write")->required();
  cal_he->add_flag("--overwrite", overwrite, "replace the output file if it exists");
  rig_option(cal_he);
  cal_he->callback([=, this] {
    if (!pairs_opt->count() && !rec_opt->count()) {
      std::cerr << "hubot calibrate hand-eye: give --pairs FILE.csv or --recording FILE.mcap\n";
      status = 2;
      return;
    }
    with_rig([=, this](const Rig& rig) {
      return calibrate_hand_eye_cmd(pairs_csv, he_recording, cal_out, overwrite, rig);
    });
  });
}

}  // namespace hubot::cli
