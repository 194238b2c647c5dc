// The learner's status (proto/ubsrl/v1/learner_service.proto LearnerStatus) in the Prometheus
// text exposition format 0.0.4, for the metrics endpoint (metrics_server.h): counters end in
// _total, units are in the names (_seconds, _transitions, _ratio), labels for the store, tier,
// actor and refusal reason, and one ubsrl_learner_info series with the run's identity. Pure:
// the same status gives the same text. docs/operations.md lists the series.
#ifndef UBSRL_SERVER_LEARNER_PROMETHEUS_TEXT_H_
#define UBSRL_SERVER_LEARNER_PROMETHEUS_TEXT_H_

#include <string>

#include "ubsrl/v1/learner_service.pb.h"

namespace ubsrl::learner {

std::string PrometheusText(const v1::LearnerStatus& status);

// `value` as a Prometheus label value: backslash, double quote and newline escaped.
std::string EscapeLabelValue(const std::string& value);

}  // namespace ubsrl::learner

#endif  // UBSRL_SERVER_LEARNER_PROMETHEUS_TEXT_H_
