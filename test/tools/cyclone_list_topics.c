/* Lists the topics of a DDS domain as Cyclone DDS sees them: every publication and
 * subscription announced by discovery (the DCPSPublication / DCPSSubscription builtin
 * topics), one "topic<TAB>type" line per distinct pair, sorted by the caller.
 *
 *   cyclone_list_topics SECONDS      (domain: ROS_DOMAIN_ID, config: CYCLONEDDS_URI)
 *
 * A second vendor's view of the graph, for the omni-topic list test. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "dds/dds.h"

#define MAX_SAMPLES 64

static void drain(dds_entity_t reader) {
  void* samples[MAX_SAMPLES] = {0};
  dds_sample_info_t infos[MAX_SAMPLES];
  for (;;) {
    int n = dds_take(reader, samples, infos, MAX_SAMPLES, MAX_SAMPLES);
    if (n <= 0) break;
    for (int i = 0; i < n; ++i) {
      if (!infos[i].valid_data) continue;
      const dds_builtintopic_endpoint_t* e = samples[i];
      printf("%s\t%s\n", e->topic_name, e->type_name);
    }
    dds_return_loan(reader, samples, n);
  }
}

int main(int argc, char** argv) {
  double seconds = argc > 1 ? atof(argv[1]) : 2.0;
  const char* dom = getenv("ROS_DOMAIN_ID");
  dds_entity_t pp = dds_create_participant(dom ? (dds_domainid_t)atoi(dom) : DDS_DOMAIN_DEFAULT, NULL, NULL);
  if (pp < 0) {
    fprintf(stderr, "cyclone_list_topics: dds_create_participant: %s\n", dds_strretcode(-pp));
    return 1;
  }
  dds_entity_t pubs = dds_create_reader(pp, DDS_BUILTIN_TOPIC_DCPSPUBLICATION, NULL, NULL);
  dds_entity_t subs = dds_create_reader(pp, DDS_BUILTIN_TOPIC_DCPSSUBSCRIPTION, NULL, NULL);
  if (pubs < 0 || subs < 0) {
    fprintf(stderr, "cyclone_list_topics: cannot read the builtin topics\n");
    return 1;
  }
  dds_sleepfor(DDS_SECS(1) * seconds);
  drain(pubs);
  drain(subs);
  dds_delete(pp);
  return 0;
}
