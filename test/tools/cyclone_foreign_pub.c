/* Publishes a type that omni does not know (test_msgs/msg/Foreign) with Cyclone DDS, the
 * second vendor, on a ROS-named topic:
 *
 *   cyclone_foreign_pub DDS_TOPIC SECONDS     (domain: ROS_DOMAIN_ID, config: CYCLONEDDS_URI)
 */
#include <stdio.h>
#include <stdlib.h>

#include "Foreign.h"
#include "dds/dds.h"

int main(int argc, char** argv) {
  const char* topic_name = argc > 1 ? argv[1] : "rt/foreign";
  double seconds = argc > 2 ? atof(argv[2]) : 10.0;
  const char* dom = getenv("ROS_DOMAIN_ID");
  dds_entity_t pp = dds_create_participant(dom ? (dds_domainid_t)atoi(dom) : DDS_DOMAIN_DEFAULT, NULL, NULL);
  if (pp < 0) {
    fprintf(stderr, "cyclone_foreign_pub: dds_create_participant: %s\n", dds_strretcode(-pp));
    return 1;
  }
  dds_entity_t topic = dds_create_topic(pp, &test_msgs_msg_dds__Foreign__desc, topic_name, NULL, NULL);
  dds_entity_t writer = dds_create_writer(pp, topic, NULL, NULL);
  if (topic < 0 || writer < 0) {
    fprintf(stderr, "cyclone_foreign_pub: cannot create the topic or writer\n");
    return 1;
  }
  test_msgs_msg_dds__Foreign_ sample = {"not omni's", 1.5};
  for (int i = 0; i < (int)(seconds * 10); ++i) {
    dds_write(writer, &sample);
    dds_sleepfor(DDS_MSECS(100));
  }
  dds_delete(pp);
  return 0;
}
