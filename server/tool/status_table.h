// The readable form of a learner's status (`ubsrl status`): a few aligned lines of run,
// stores, rate limiter and ingestion figures, the latest evaluation and training metrics,
// then one row per actor.
#ifndef UBSRL_SERVER_TOOL_STATUS_TABLE_H_
#define UBSRL_SERVER_TOOL_STATUS_TABLE_H_

#include <string>

#include "ubsrl/v1/learner_service.pb.h"

namespace ubsrl::tool {

std::string StatusTable(const v1::LearnerStatus& status);

}  // namespace ubsrl::tool

#endif  // UBSRL_SERVER_TOOL_STATUS_TABLE_H_
