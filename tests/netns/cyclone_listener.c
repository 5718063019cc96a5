/* hubot_cyclone_listener: a subscriber of another DDS vendor (Eclipse Cyclone DDS, its types
 * made by its own idlc from Hubot's IDL files), to show that Hubot's wire is standard DDS.
 *
 *   hubot_cyclone_listener DOMAIN SECONDS
 *
 * Reads robot/measured_cp and vision/landmarks (best effort, as their writers offer) for
 * SECONDS, then prints per topic the samples taken and the last one's values:
 *   robot/measured_cp N valid V frame F left_x X right_y Y
 *   vision/landmarks N frame F items K ids I...
 * Exit status 0 when it ran, 1 on a DDS error. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "dds/dds.h"
#include "robot.h"
#include "vision.h"

#define MAX_SAMPLES 64

static int fail(const char* what, dds_return_t rc) {
  fprintf(stderr, "hubot_cyclone_listener: %s: %s\n", what, dds_strretcode(rc));
  return 1;
}

int main(int argc, char** argv) {
  if (argc != 3) {
    fprintf(stderr, "usage: hubot_cyclone_listener DOMAIN SECONDS\n");
    return 2;
  }
  const dds_domainid_t domain = (dds_domainid_t)atoi(argv[1]);
  const double seconds = atof(argv[2]);
  const dds_entity_t participant = dds_create_participant(domain, NULL, NULL);
  if (participant < 0) return fail("participant", participant);

  dds_qos_t* qos = dds_create_qos();
  dds_qset_reliability(qos, DDS_RELIABILITY_BEST_EFFORT, 0);
  dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, MAX_SAMPLES);
  const dds_entity_t robot_topic = dds_create_topic(participant, &hubot_msg_RobotState_desc, "robot/measured_cp", NULL, NULL);
  const dds_entity_t vision_topic = dds_create_topic(participant, &hubot_msg_Landmarks_desc, "vision/landmarks", NULL, NULL);
  if (robot_topic < 0) return fail("topic robot/measured_cp", robot_topic);
  if (vision_topic < 0) return fail("topic vision/landmarks", vision_topic);
  const dds_entity_t robot_reader = dds_create_reader(participant, robot_topic, qos, NULL);
  const dds_entity_t vision_reader = dds_create_reader(participant, vision_topic, qos, NULL);
  dds_delete_qos(qos);
  if (robot_reader < 0) return fail("reader robot/measured_cp", robot_reader);
  if (vision_reader < 0) return fail("reader vision/landmarks", vision_reader);

  void* robot_samples[MAX_SAMPLES] = {0};
  void* vision_samples[MAX_SAMPLES] = {0};
  dds_sample_info_t infos[MAX_SAMPLES];
  unsigned long robot_count = 0, vision_count = 0;
  hubot_msg_RobotState last_robot;
  memset(&last_robot, 0, sizeof last_robot);
  char robot_frame[64] = "", vision_frame[64] = "", ids[64] = "";
  unsigned vision_items = 0;

  const dds_time_t end = dds_time() + (dds_duration_t)(seconds * 1e9);
  while (dds_time() < end) {
    dds_return_t n = dds_take(robot_reader, robot_samples, infos, MAX_SAMPLES, MAX_SAMPLES);
    if (n < 0) return fail("take robot/measured_cp", n);
    for (int i = 0; i < n; ++i) {
      if (!infos[i].valid_data) continue;
      const hubot_msg_RobotState* s = robot_samples[i];
      ++robot_count;
      last_robot.valid = s->valid;
      last_robot.arms[0] = s->arms[0];
      last_robot.arms[1] = s->arms[1];
      snprintf(robot_frame, sizeof robot_frame, "%s", s->header.frame_id ? s->header.frame_id : "");
    }
    if (n > 0) dds_return_loan(robot_reader, robot_samples, n);
    n = dds_take(vision_reader, vision_samples, infos, MAX_SAMPLES, MAX_SAMPLES);
    if (n < 0) return fail("take vision/landmarks", n);
    for (int i = 0; i < n; ++i) {
      if (!infos[i].valid_data) continue;
      const hubot_msg_Landmarks* s = vision_samples[i];
      ++vision_count;
      snprintf(vision_frame, sizeof vision_frame, "%s", s->header.frame_id ? s->header.frame_id : "");
      vision_items = s->items._length;
      ids[0] = 0;
      for (unsigned k = 0; k < s->items._length && k < 8; ++k) {
        char one[12];
        snprintf(one, sizeof one, "%s%u", k ? "," : "", s->items._buffer[k].id);
        strncat(ids, one, sizeof ids - strlen(ids) - 1);
      }
    }
    if (n > 0) dds_return_loan(vision_reader, vision_samples, n);
    dds_sleepfor(DDS_MSECS(5));
  }
  printf("robot/measured_cp %lu valid %d frame %s left_x %.6f right_y %.6f\n", robot_count, last_robot.valid ? 1 : 0,
         robot_frame[0] ? robot_frame : "-", last_robot.arms[0].tip.position.x, last_robot.arms[1].tip.position.y);
  printf("vision/landmarks %lu frame %s items %u ids %s\n", vision_count, vision_frame[0] ? vision_frame : "-", vision_items,
         ids[0] ? ids : "-");
  dds_delete(participant);
  return 0;
}
