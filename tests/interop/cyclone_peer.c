/* hov_cyclone_peer: a Cyclone DDS 0.10 participant built from idl/hov_msgs.idl (Cyclone's idlc, C
 * binding), for the interoperability test (tests/interop/cyclone_test.sh, issue 13).
 *
 *   hov_cyclone_peer DOMAIN SECONDS THRUSTER EFFICIENCY
 *
 * Writes one hov/thruster_health sample (vehicle 1, THRUSTER counted from 0, EFFICIENCY in
 * [0, 1]; reliable, transient local, as the profile health_writer) and reads hov/state of vehicle
 * 1 (reliable, volatile, as control_reader) for SECONDS, printing one line per state:
 *   state SEQUENCE SOURCE_TIME THRUSTERS EFFICIENCY_OF_THRUSTER POSE_X POSE_Y POSE_Z POSE_PSI
 * It also offers a hov/thruster_command writer (deadline 0.25 s, as control_writer) that never writes: the vehicle waits for a command
 * writer and a state reader before its first state, so its start shows that it discovered and
 * matched both of this participant's endpoints.
 * Exit 0 when at least one state was read, 1 when none, 2 on a bad argument or a DDS error. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "dds/dds.h"
#include "hov_msgs.h"

static int fail(const char* what, dds_return_t rc) {
  fprintf(stderr, "hov_cyclone_peer: %s: %s\n", what, dds_strretcode(rc));
  return 2;
}

/* A reliable writer (is_writer) or reader on a new topic `name`, KEEP_LAST `depth`. */
static dds_entity_t endpoint(dds_entity_t participant, const dds_topic_descriptor_t* type, const char* name, int is_writer,
                             dds_durability_kind_t durability, int32_t depth, dds_duration_t deadline) {
  const dds_entity_t topic = dds_create_topic(participant, type, name, NULL, NULL);
  if (topic < 0) return topic;
  dds_qos_t* qos = dds_create_qos();
  dds_qset_reliability(qos, DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
  dds_qset_durability(qos, durability);
  dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, depth);
  dds_qset_deadline(qos, deadline);
  const dds_entity_t entity = is_writer ? dds_create_writer(participant, topic, qos, NULL) : dds_create_reader(participant, topic, qos, NULL);
  dds_delete_qos(qos);
  return entity;
}

int main(int argc, char** argv) {
  if (argc != 5) {
    fprintf(stderr, "usage: hov_cyclone_peer DOMAIN SECONDS THRUSTER EFFICIENCY\n");
    return 2;
  }
  char* end = NULL;
  const long domain = strtol(argv[1], &end, 10);
  if (*end != '\0' || domain < 0 || domain > 232) {
    fprintf(stderr, "hov_cyclone_peer: DOMAIN %s: not an integer in [0, 232]\n", argv[1]);
    return 2;
  }
  const double seconds = strtod(argv[2], &end);
  if (*end != '\0' || !(seconds > 0.0 && seconds <= 600.0)) {
    fprintf(stderr, "hov_cyclone_peer: SECONDS %s: not in (0, 600]\n", argv[2]);
    return 2;
  }
  const long thruster = strtol(argv[3], &end, 10);
  if (*end != '\0' || thruster < 0 || thruster > 1023) {
    fprintf(stderr, "hov_cyclone_peer: THRUSTER %s: not an integer in [0, 1023]\n", argv[3]);
    return 2;
  }
  const double efficiency = strtod(argv[4], &end);
  if (*end != '\0' || !(efficiency >= 0.0 && efficiency <= 1.0)) {
    fprintf(stderr, "hov_cyclone_peer: EFFICIENCY %s: not in [0, 1]\n", argv[4]);
    return 2;
  }

  const dds_entity_t participant = dds_create_participant((dds_domainid_t)domain, NULL, NULL);
  if (participant < 0) return fail("create participant", participant);

  /* hov/thruster_health: one fault, kept for late joiners (the profile health_writer). */
  const dds_entity_t health_writer =
      endpoint(participant, &hov_msg_ThrusterHealth_desc, "hov/thruster_health", 1, DDS_DURABILITY_TRANSIENT_LOCAL, 1, DDS_INFINITY);
  if (health_writer < 0) return fail("create writer hov/thruster_health", health_writer);
  /* hov/state: the live stream (control_reader). */
  const dds_entity_t state_reader =
      endpoint(participant, &hov_msg_VehicleState_desc, "hov/state", 0, DDS_DURABILITY_VOLATILE, 10, DDS_INFINITY);
  if (state_reader < 0) return fail("create reader hov/state", state_reader);
  /* hov/thruster_command: matched, silent. The vehicle's reader requests a deadline (2.5 periods,
   * 0.25 s): the offer must be as tight. */
  const dds_entity_t command_writer =
      endpoint(participant, &hov_msg_ThrusterCommand_desc, "hov/thruster_command", 1, DDS_DURABILITY_VOLATILE, 10, DDS_MSECS(250));
  if (command_writer < 0) return fail("create writer hov/thruster_command", command_writer);

  hov_msg_ThrusterHealth health;
  memset(&health, 0, sizeof health);
  health.vehicle_id = 1;
  health.thruster = (uint32_t)thruster;
  health.efficiency = efficiency;
  const dds_return_t written = dds_write(health_writer, &health);
  if (written != DDS_RETCODE_OK) return fail("write hov/thruster_health", written);

  long states = 0;
  const dds_time_t until = dds_time() + (dds_duration_t)(seconds * 1e9);
  while (dds_time() < until) {
    void* samples[1] = {NULL};
    dds_sample_info_t info[1];
    const dds_return_t n = dds_take(state_reader, samples, info, 1, 1);
    if (n < 0) return fail("take hov/state", n);
    if (n == 0) {
      dds_sleepfor(DDS_MSECS(10));
      continue;
    }
    const hov_msg_VehicleState* s = (const hov_msg_VehicleState*)samples[0];
    if (info[0].valid_data && s->vehicle_id == 1) {
      ++states;
      const double e = (uint32_t)thruster < s->true_efficiency._length ? s->true_efficiency._buffer[thruster] : NAN;
      printf("state %llu %.6f %u %.6f %.6f %.6f %.6f %.6f\n", (unsigned long long)s->header.source_sequence,
             s->header.source_time, (unsigned)s->thrust_applied._length, e, s->pose[0], s->pose[1], s->pose[2], s->pose[3]);
      fflush(stdout);
    }
    dds_return_loan(state_reader, samples, n);
  }
  dds_delete(participant);
  fprintf(stderr, "hov_cyclone_peer: %ld states read\n", states);
  return states > 0 ? 0 : 1;
}
