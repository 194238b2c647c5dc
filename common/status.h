// Status helpers used at every boundary that can fail (STYLE.md: absl::Status everywhere,
// one conversion to grpc::Status at the RPC edge).
#ifndef UBSRL_COMMON_STATUS_H_
#define UBSRL_COMMON_STATUS_H_

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/string_view.h"

// Returns from the enclosing function when `expr` (an absl::Status) is not OK.
#define UBSRL_RETURN_IF_ERROR(expr)                \
  do {                                             \
    ::absl::Status ubsrl_status_ = (expr);         \
    if (!ubsrl_status_.ok()) return ubsrl_status_; \
  } while (false)

#define UBSRL_STATUS_CONCAT_INNER_(a, b) a##b
#define UBSRL_STATUS_CONCAT_(a, b) UBSRL_STATUS_CONCAT_INNER_(a, b)

// `lhs = value of rexpr` (an absl::StatusOr<T>), or returns its error.
#define UBSRL_ASSIGN_OR_RETURN(lhs, rexpr) \
  UBSRL_ASSIGN_OR_RETURN_IMPL_(UBSRL_STATUS_CONCAT_(ubsrl_statusor_, __LINE__), lhs, rexpr)
#define UBSRL_ASSIGN_OR_RETURN_IMPL_(tmp, lhs, rexpr) \
  auto tmp = (rexpr);                                 \
  if (!tmp.ok()) return std::move(tmp).status();      \
  lhs = std::move(tmp).value()

namespace ubsrl {

// `status` with its message prefixed by "context: " (the same code); OK stays OK.
inline absl::Status WithContext(absl::string_view context, const absl::Status& status) {
  if (status.ok()) return status;
  return absl::Status(status.code(), absl::StrCat(context, ": ", status.message()));
}

}  // namespace ubsrl

#endif  // UBSRL_COMMON_STATUS_H_
