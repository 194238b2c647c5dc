#include "server/trainer/run_config.h"

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"
#include "absl/strings/strip.h"
#include "common/algo/config_validation.h"
#include "google/protobuf/descriptor.h"
#include "google/protobuf/message.h"
#include "google/protobuf/text_format.h"
#include "google/protobuf/util/field_comparator.h"
#include "google/protobuf/util/message_differencer.h"

namespace ubsrl::trainer {
namespace {

using google::protobuf::FieldDescriptor;
using google::protobuf::Message;

void FillDefaults(Message* message) {
  const google::protobuf::Descriptor* d = message->GetDescriptor();
  const google::protobuf::Reflection* r = message->GetReflection();
  for (int k = 0; k < d->field_count(); ++k) {
    const FieldDescriptor* f = d->field(k);
    if (f->is_repeated()) continue;
    if (f->cpp_type() == FieldDescriptor::CPPTYPE_MESSAGE) {
      FillDefaults(r->MutableMessage(message, f));
      continue;
    }
    if (r->HasField(*message, f)) continue;
    switch (f->cpp_type()) {
      case FieldDescriptor::CPPTYPE_INT32:
        r->SetInt32(message, f, f->default_value_int32());
        break;
      case FieldDescriptor::CPPTYPE_INT64:
        r->SetInt64(message, f, f->default_value_int64());
        break;
      case FieldDescriptor::CPPTYPE_UINT32:
        r->SetUInt32(message, f, f->default_value_uint32());
        break;
      case FieldDescriptor::CPPTYPE_UINT64:
        r->SetUInt64(message, f, f->default_value_uint64());
        break;
      case FieldDescriptor::CPPTYPE_DOUBLE:
        r->SetDouble(message, f, f->default_value_double());
        break;
      case FieldDescriptor::CPPTYPE_FLOAT:
        r->SetFloat(message, f, f->default_value_float());
        break;
      case FieldDescriptor::CPPTYPE_BOOL:
        r->SetBool(message, f, f->default_value_bool());
        break;
      case FieldDescriptor::CPPTYPE_ENUM:
        r->SetEnum(message, f, f->default_value_enum());
        break;
      case FieldDescriptor::CPPTYPE_STRING:
        r->SetString(message, f, f->default_value_string());
        break;
      case FieldDescriptor::CPPTYPE_MESSAGE:
        break;
    }
  }
}

// OmniSafe's PPOLag / CPO values for the fields an on-policy run leaves unset (the shared
// defaults suit the off-policy algorithms), and no random warm-up: every action must come
// from the policy being improved.
void OnPolicyDefaults(proto::TrainConfig* c) {
  proto::AlgorithmConfig* a = c->mutable_algorithm();
  const bool cpo = a->algo() == "cpo";
  if (!c->has_start_steps()) c->set_start_steps(0);
  if (!c->has_update_after()) c->set_update_after(0);
  if (!c->has_update_every()) c->set_update_every(1);
  if (!a->has_actor_lr()) a->set_actor_lr(3e-4);
  if (!a->has_critic_lr()) a->set_critic_lr(cpo ? 1e-3 : 3e-4);
  if (!a->has_max_grad_norm()) a->set_max_grad_norm(40.0);
  if (!a->has_lagrange_lr()) a->set_lagrange_lr(0.035);
  if (!a->has_lagrange_init()) a->set_lagrange_init(0.001);
  if (!a->has_target_kl()) a->set_target_kl(cpo ? 0.01 : 0.02);
  if (cpo && !a->has_update_iters()) a->set_update_iters(10);
  if (cpo && !a->has_minibatch_size()) a->set_minibatch_size(128);
  for (proto::NetworkConfig* net : {a->mutable_actor(), a->mutable_critic()}) {
    if (net->hidden_size() == 0) {
      net->add_hidden(64);
      net->add_hidden(64);
    }
    if (!net->has_activation()) net->set_activation("tanh");
  }
}

// OmniSafe's TD3Lag / SACLag multiplier values for the fields such a run leaves unset:
// lambda_lr 0.001 at each of its updates, one per env step; ours come updates_per_round
// (default 1) every update_every (default 2) env steps, so 0.002 per update keeps its rate
// per env step at the defaults.
void LagrangianDefaults(proto::TrainConfig* c) {
  proto::AlgorithmConfig* a = c->mutable_algorithm();
  if (!a->has_lagrange_lr()) a->set_lagrange_lr(0.002);
  if (!a->has_lagrange_init()) a->set_lagrange_init(0.001);
}

// FSRL's CVPO values for the fields a cvpo run leaves unset.
void CvpoDefaults(proto::TrainConfig* c) {
  proto::AlgorithmConfig* a = c->mutable_algorithm();
  if (!c->has_update_every()) c->set_update_every(5);  // FSRL: 0.2 updates per env step
  if (!a->has_actor_lr()) a->set_actor_lr(5e-4);
  if (!a->has_critic_lr()) a->set_critic_lr(1e-3);
  if (!a->has_tau()) a->set_tau(0.05);
  if (!a->has_batch_size()) a->set_batch_size(256);
  for (proto::NetworkConfig* net : {a->mutable_actor(), a->mutable_critic()}) {
    if (net->hidden_size() == 0) {
      net->add_hidden(128);
      net->add_hidden(128);
    }
  }
}

}  // namespace

proto::TrainConfig ResolveConfig(const proto::TrainConfig& config, int scenario_robots) {
  proto::TrainConfig resolved = config;
  if (resolved.robots() == 0) resolved.set_robots(scenario_robots);
  if (algo::AlgorithmIsOnPolicy(resolved.algorithm().algo())) OnPolicyDefaults(&resolved);
  if (resolved.algorithm().algo() == "cvpo") CvpoDefaults(&resolved);
  if (resolved.algorithm().algo() == "td3_lag" || resolved.algorithm().algo() == "sac_lag") {
    LagrangianDefaults(&resolved);
  }
  FillDefaults(&resolved);
  return resolved;
}

absl::Status CheckResumable(const proto::TrainConfig& checkpointed,
                            const proto::TrainConfig& requested) {
  std::string report;
  {
    // The reporter's output reaches `report` only once the differencer is destroyed.
    google::protobuf::util::DefaultFieldComparator comparator;
    comparator.set_treat_nan_as_equal(true);  // sac_target_entropy defaults to nan
    google::protobuf::util::MessageDifferencer differ;
    differ.set_field_comparator(&comparator);
    const google::protobuf::Descriptor* d = proto::TrainConfig::descriptor();
    for (const char* name :
         {"steps", "eval_every", "eval_episodes", "checkpoint_every", "checkpoint_replay"}) {
      differ.IgnoreField(d->FindFieldByName(name));
    }
    differ.set_report_ignores(false);
    differ.ReportDifferencesToString(&report);
    if (differ.Compare(checkpointed, requested)) return absl::OkStatus();
  }
  // One "modified: field: old -> new" per line; join them onto the error's one line.
  const std::vector<absl::string_view> lines =
      absl::StrSplit(absl::StripSuffix(report, "\n"), '\n');
  return absl::FailedPreconditionError(absl::StrCat(
      "the config differs from the checkpoint's (only steps, eval_every, eval_episodes, "
      "checkpoint_every and checkpoint_replay may change on resume): ",
      absl::StrJoin(lines, "; ")));
}

std::string ConfigText(const proto::TrainConfig& config) {
  std::string text;
  google::protobuf::TextFormat::PrintToString(config, &text);
  return text;
}

}  // namespace ubsrl::trainer
