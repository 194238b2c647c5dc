// ubsrl-bench-ingest: transitions/s the learner accepts into its stores from S synthetic
// actor streams over loopback while it does not train, beside the raw gRPC rate of the same
// messages (bench/raw_ingest_service.h: a service that only counts and acks). The ratio
// learner / raw is the cost of everything the learner adds: validation, the sequence rule,
// the queue and the learner thread's inserts into U_S/U_D.
//
// The learner runs in this process (learner.h Learner + LearnerService behind a
// grpc::Server on 127.0.0.1:0) with bench/learner_process.h's IngestOnlyConfig: its rate
// limiter never asks for an update round, so nothing holds ingestion back. Each stream is a
// process of its own (this binary re-executed as one synthetic actor,
// bench/synthetic_actor.h), as actors are: its own gRPC client, TCP connection and flow
// control. Rows are formation_circle's (3 robots, 292 floats), built once with valid values.
// The rate is the learner's transitions_stored counter (the raw service's row count) over
// --seconds, --warmup seconds after every stream connected and the learner reached its
// steady state (U_S full: each insert overwrites the oldest row; the first fill of its 1e6
// rows page-faults 1.2 GB in). CPU is cores used meanwhile (utime + stime per second) by the
// server process and by all streams together.
//
// --hold-streams N: N streams held for --seconds against a separate `ubsrl-learner` process
// (build/bin), whose peak resident set (VmHWM of /proc/PID/status) is read before it is
// stopped by its pid. Either way a run has no errors when every stream ends OK with all of
// its batches acked, the learner stored exactly what it acked and refused nothing.
//
//   ubsrl-bench-ingest [--streams S] [--batch B] [--seconds T] [--warmup W] [--json]
//   ubsrl-bench-ingest --hold-streams 64 --seconds 60 [--batch B] [--json]
#include <grpcpp/grpcpp.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <functional>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "absl/flags/flag.h"
#include "absl/flags/parse.h"
#include "absl/flags/usage.h"
#include "absl/status/statusor.h"
#include "absl/strings/escaping.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "common/algo/transition.h"
#include "common/child_process.h"
#include "common/process_setup.h"
#include "common/stop_signal.h"
#include "server/learner/bench/bench_support.h"
#include "server/learner/bench/learner_process.h"
#include "server/learner/bench/raw_ingest_service.h"
#include "server/learner/bench/synthetic_actor.h"
#include "server/learner/learner.h"
#include "server/learner/learner_service.h"
#include "server/trainer/checkpoint_policy.h"
#include "sim/registry.h"

ABSL_FLAG(int, streams, 2, "synthetic actor streams (one process each)");
ABSL_FLAG(int, batch, 256, "transitions per batch");
ABSL_FLAG(double, seconds, 10, "measured seconds per phase");
ABSL_FLAG(double, warmup, 2,
          "seconds between the streams connected (and the learner's store full) and the "
          "measurement");
ABSL_FLAG(int, hold_streams, 0,
          "hold this many streams against a separate ubsrl-learner and report its peak RSS "
          "(0: the learner / raw gRPC comparison)");
ABSL_FLAG(int, max_unacked, 64,
          "batches each stream may have sent and not acked (ubsrl-actor --max-unacked-batches)");
ABSL_FLAG(bool, json, false, "print JSON");
ABSL_FLAG(std::string, synthetic_actor, "",
          "internal: run as one synthetic actor streaming to this address until SIGTERM");
ABSL_FLAG(std::string, actor_id, "bench-ingest", "internal: the synthetic actor's id");
ABSL_FLAG(std::string, report, "", "internal: where the synthetic actor writes its counts");

namespace ubsrl::learner::bench {
namespace {

using Clock = std::chrono::steady_clock;
constexpr char kScenario[] = "formation_circle";
constexpr std::chrono::seconds kConnectTimeout{30}, kFillTimeout{120}, kStopTimeout{20};

double Seconds(Clock::duration d) { return std::chrono::duration<double>(d).count(); }

// ---- the synthetic actor process ----------------------------------------------------------

int SyntheticActorMain() {
  StopSignalScope signals;
  const SyntheticActorResult r =
      RunSyntheticActor({.address = absl::GetFlag(FLAGS_synthetic_actor),
                         .id = absl::GetFlag(FLAGS_actor_id),
                         .batch = absl::GetFlag(FLAGS_batch),
                         .max_unacked = absl::GetFlag(FLAGS_max_unacked)});
  std::ofstream(absl::GetFlag(FLAGS_report))
      << r.batches_sent << " " << r.batches_acked << " " << r.transitions_sent << " "
      << r.status.ToString() << "\n";
  return r.status.ok() ? 0 : 1;
}

// ---- one measured phase -------------------------------------------------------------------

// What a phase reads of the server it measures.
struct Probe {
  std::function<absl::StatusOr<int64_t>()> transitions;  // stored (or counted) so far
  std::function<int()> streams;                          // streams connected so far
  // The learner's steady state: U_S is full, so every insert overwrites its oldest row
  // (the first fill page-faults 1.2 GB in). Null: ready at once.
  std::function<bool()> ready;
  pid_t server_pid;
};

struct Phase {
  double transitions_per_second = 0, server_cores = 0, streams_cores = 0;
  double fill_per_second = 0;                        // while U_S filled (0 without a ready probe)
  int64_t server_rss_start = 0, server_rss_end = 0;  // VmRSS as the window opens and closes
  int64_t batches_sent = 0, batches_acked = 0, transitions_acked = 0;
  std::vector<std::string> errors;
};

// Starts `streams` synthetic actors against `address`, measures, stops them by pid and reads
// their reports.
absl::StatusOr<Phase> RunPhase(const std::string& address, const Probe& probe, int streams,
                               int batch, const TempDir& dir, const std::string& name) {
  std::vector<Child> actors;
  for (int k = 0; k < streams; ++k) {
    const std::string id = absl::StrFormat("%s-%d", name, k);
    absl::StatusOr<Child> child =
        Child::Spawn({ExecutableDir() + "/ubsrl-bench-ingest", "--synthetic_actor=" + address,
                      "--actor_id=" + id, absl::StrFormat("--batch=%d", batch),
                      absl::StrFormat("--max_unacked=%d", absl::GetFlag(FLAGS_max_unacked)),
                      "--report=" + dir.File(id + ".report")},
                     dir.File(id + ".log"));
    if (!child.ok()) return child.status();
    actors.push_back(*std::move(child));
  }
  const Clock::time_point deadline = Clock::now() + kConnectTimeout;
  while (probe.streams() < streams) {
    for (int k = 0; k < streams; ++k) {
      if (std::optional<int> code = actors[k].process.Poll()) {
        const std::string id = absl::StrFormat("%s-%d", name, k);
        std::ifstream report(dir.File(id + ".report"));
        std::string line;
        std::getline(report, line);
        return absl::InternalError(absl::StrFormat("synthetic actor %s exited with %d (%s) %s", id,
                                                   *code, line, actors[k].LogTail()));
      }
    }
    if (Clock::now() > deadline) return absl::DeadlineExceededError("streams did not connect");
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  double fill_per_second = 0;
  if (probe.ready) {
    const Clock::time_point fill_start = Clock::now();
    absl::StatusOr<int64_t> filled0 = probe.transitions();
    while (!probe.ready()) {
      if (Clock::now() > deadline + kFillTimeout) {
        return absl::DeadlineExceededError("the learner's store did not fill");
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    absl::StatusOr<int64_t> filled1 = probe.transitions();
    if (!filled0.ok()) return filled0.status();
    if (!filled1.ok()) return filled1.status();
    fill_per_second = (*filled1 - *filled0) / Seconds(Clock::now() - fill_start);
  }
  std::this_thread::sleep_for(std::chrono::duration<double>(absl::GetFlag(FLAGS_warmup)));

  const int64_t rss0 = MemoryBytes(probe.server_pid, "VmRSS").value_or(0);
  const Clock::time_point t0 = Clock::now();
  const double server0 = CpuSeconds(probe.server_pid).value_or(0), streams0 = CpuSeconds(actors);
  absl::StatusOr<int64_t> n0 = probe.transitions();
  std::this_thread::sleep_for(std::chrono::duration<double>(absl::GetFlag(FLAGS_seconds)));
  absl::StatusOr<int64_t> n1 = probe.transitions();
  const double server1 = CpuSeconds(probe.server_pid).value_or(0), streams1 = CpuSeconds(actors);
  const double dt = Seconds(Clock::now() - t0);
  const int64_t rss1 = MemoryBytes(probe.server_pid, "VmRSS").value_or(0);
  if (!n0.ok()) return n0.status();
  if (!n1.ok()) return n1.status();

  Phase p;
  p.fill_per_second = fill_per_second;
  p.server_rss_start = rss0;
  p.server_rss_end = rss1;
  p.transitions_per_second = (*n1 - *n0) / dt;
  p.server_cores = (server1 - server0) / dt;
  p.streams_cores = (streams1 - streams0) / dt;
  const std::vector<int> codes = StopAll(actors, kStopTimeout);
  for (int k = 0; k < streams; ++k) {
    const std::string id = absl::StrFormat("%s-%d", name, k);
    std::ifstream report(dir.File(id + ".report"));
    int64_t sent = 0, acked = 0, rows = 0;
    std::string status;
    if (!(report >> sent >> acked >> rows) || !std::getline(report >> std::ws, status)) {
      p.errors.push_back(
          absl::StrFormat("%s: exit %d without a report: %s", id, codes[k], actors[k].LogTail()));
      continue;
    }
    p.batches_sent += sent;
    p.batches_acked += acked;
    p.transitions_acked += acked * batch;
    if (codes[k] != 0 || status != "OK") {
      p.errors.push_back(absl::StrFormat("%s: exit %d, %s", id, codes[k], status));
    }
  }
  return p;
}

// The learner's own errors after its streams ended: refusals, duplicates, and stored !=
// acked (waiting up to 5 s for the queue to drain).
void CheckLearner(const std::function<v1::IngestStatus()>& ingest, const Phase& phase,
                  std::vector<std::string>* errors) {
  const Clock::time_point deadline = Clock::now() + std::chrono::seconds(5);
  v1::IngestStatus s = ingest();
  while (s.transitions_stored() < phase.transitions_acked && Clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    s = ingest();
  }
  if (s.transitions_stored() != phase.transitions_acked) {
    errors->push_back(absl::StrFormat("the learner stored %d transitions, acked %d",
                                      s.transitions_stored(), phase.transitions_acked));
  }
  for (const auto& [reason, n] : s.refused_transitions()) {
    errors->push_back(absl::StrFormat("%d transitions refused (%s)", n, reason));
  }
  if (s.duplicate_transitions() > 0) {
    errors->push_back(absl::StrFormat("%d duplicate transitions", s.duplicate_transitions()));
  }
}

// `service` on 127.0.0.1 with a port of the system's choosing, as ubsrl-learner serves it.
absl::StatusOr<std::unique_ptr<grpc::Server>> Serve(grpc::Service* service, int width,
                                                    std::string* address) {
  grpc::ServerBuilder builder;
  int port = 0;
  builder.AddListeningPort("127.0.0.1:0", grpc::InsecureServerCredentials(), &port);
  builder.RegisterService(service);
  // The largest batch plus room for its episode ends and framing.
  builder.SetMaxReceiveMessageSize(BatchLimits().max_transitions * width * 4 + (1 << 20));
  builder.SetMaxSendMessageSize(64 << 20);
  std::unique_ptr<grpc::Server> server = builder.BuildAndStart();
  if (server == nullptr || port == 0) return absl::UnavailableError("cannot listen on 127.0.0.1");
  *address = absl::StrFormat("127.0.0.1:%d", port);
  return server;
}

// ---- reports --------------------------------------------------------------------------------

double MegabytesPerSecond(double transitions_per_second, int width) {
  return transitions_per_second * width * sizeof(float) / 1e6;
}

std::string JsonPhase(const Phase& p, int width) {
  return absl::StrFormat(
      "{\"transitions_per_second\": %.0f, \"mb_per_second\": %.1f, \"server_cores\": %.3f, "
      "\"streams_cores\": %.3f, \"batches_sent\": %d, \"batches_acked\": %d, "
      "\"first_fill_transitions_per_second\": %.0f}",
      p.transitions_per_second, MegabytesPerSecond(p.transitions_per_second, width), p.server_cores,
      p.streams_cores, p.batches_sent, p.batches_acked, p.fill_per_second);
}

std::string JsonErrors(const std::vector<std::string>& errors) {
  std::vector<std::string> quoted;
  for (const std::string& e : errors) quoted.push_back(absl::StrFormat("\"%s\"", absl::CEscape(e)));
  return "[" + absl::StrJoin(quoted, ", ") + "]";
}

void PrintErrors(const std::vector<std::string>& errors) {
  absl::PrintF("errors: %s\n", errors.empty() ? "none" : "");
  for (const std::string& e : errors) absl::PrintF("  %s\n", e.c_str());
}

// ---- the learner against raw gRPC ---------------------------------------------------------

int CompareMain(int streams, int batch) {
  absl::StatusOr<std::unique_ptr<TempDir>> dir = TempDir::Create("ubsrl_bench_ingest");
  if (!dir.ok()) {
    absl::FPrintF(stderr, "ubsrl-bench-ingest: %s\n", dir.status().ToString().c_str());
    return 1;
  }
  const LearnerOptions options{.out_dir = (*dir)->File("run"), .progress = nullptr};
  absl::StatusOr<std::unique_ptr<Learner>> made =
      Learner::Create(IngestOnlyConfig(kScenario), options);
  if (!made.ok()) {
    absl::FPrintF(stderr, "ubsrl-bench-ingest: %s\n", made.status().ToString().c_str());
    return 1;
  }
  Learner& learner = **made;
  const int width = learner.experiment().transition_width();
  std::vector<std::string> errors;

  absl::StatusOr<Phase> raw;
  {
    RawIngestService service(learner.experiment());
    std::string address;
    absl::StatusOr<std::unique_ptr<grpc::Server>> server = Serve(&service, width, &address);
    if (!server.ok()) {
      absl::FPrintF(stderr, "ubsrl-bench-ingest: %s\n", server.status().ToString());
      return 1;
    }
    raw =
        RunPhase(address,
                 {.transitions = [&]() -> absl::StatusOr<int64_t> { return service.transitions(); },
                  .streams = [&] { return service.streams(); },
                  .server_pid = getpid()},
                 streams, batch, **dir, "raw");
    (*server)->Shutdown(std::chrono::system_clock::now() + std::chrono::seconds(2));
  }

  absl::StatusOr<Phase> ingest;
  {
    LearnerService service(&learner, learner.counters(), options.limits);
    learner.set_service(&service);
    std::string address;
    absl::StatusOr<std::unique_ptr<grpc::Server>> server = Serve(&service, width, &address);
    if (!server.ok()) {
      absl::FPrintF(stderr, "ubsrl-bench-ingest: %s\n", server.status().ToString());
      return 1;
    }
    absl::StatusOr<trainer::TrainResult> result;
    std::thread run([&] { result = learner.Run(); });
    ingest = RunPhase(address,
                      {.transitions = [&]() -> absl::StatusOr<int64_t> {
                         return learner.counters()->transitions_stored();
                       },
                       .streams = [&] { return service.actors().size(); },
                       .ready =
                           [&] {
                             v1::LearnerStatus s;
                             learner.FillStatus(&s);
                             return s.safe_store().size() >= s.safe_store().capacity();
                           },
                       .server_pid = getpid()},
                      streams, batch, **dir, "learner");
    if (ingest.ok()) {
      CheckLearner(
          [&] {
            v1::LearnerStatus s;
            learner.FillStatus(&s);
            return s.ingest();
          },
          *ingest, &errors);
    }
    RequestStop();
    run.join();
    (*server)->Shutdown(std::chrono::system_clock::now() + std::chrono::seconds(2));
    learner.set_service(nullptr);
    if (!result.ok()) errors.push_back("the learner failed: " + result.status().ToString());
  }
  for (const absl::StatusOr<Phase>* p : {&raw, &ingest}) {
    if (!p->ok()) {
      absl::FPrintF(stderr, "ubsrl-bench-ingest: %s\n", p->status().ToString().c_str());
      return 1;
    }
    errors.insert(errors.end(), (*p)->errors.begin(), (*p)->errors.end());
  }

  const double ratio = ingest->transitions_per_second / raw->transitions_per_second;
  if (absl::GetFlag(FLAGS_json)) {
    absl::PrintF(
        "{\"cpu\": \"%s\", \"scenario\": \"%s\", \"width\": %d, \"streams\": %d, \"batch\": %d, "
        "\"seconds\": %.1f,\n \"raw\": %s,\n \"learner\": %s,\n \"learner_over_raw\": %.3f, "
        "\"errors\": %s}\n",
        absl::CEscape(CpuModel()), kScenario, width, streams, batch, absl::GetFlag(FLAGS_seconds),
        JsonPhase(*raw, width), JsonPhase(*ingest, width), ratio, JsonErrors(errors));
  } else {
    absl::PrintF("%s\n%s (%d robots): rows of %d floats, batches of %d, %d stream(s), %.1f s\n",
                 CpuModel().c_str(), kScenario, learner.experiment().robots(), width, batch,
                 streams, absl::GetFlag(FLAGS_seconds));
    absl::PrintF("%-9s %14s %9s %11s %12s\n", "", "transitions/s", "MB/s", "server CPU",
                 "streams CPU");
    for (const auto& [name, p] : {std::pair{"raw gRPC", &*raw}, std::pair{"learner", &*ingest}}) {
      absl::PrintF("%-9s %14.0f %9.1f %11.2f %12.2f\n", name, p->transitions_per_second,
                   MegabytesPerSecond(p->transitions_per_second, width), p->server_cores,
                   p->streams_cores);
    }
    absl::PrintF("learner / raw: %.3f (steady state); while U_S first filled: %.0f transitions/s\n",
                 ratio, ingest->fill_per_second);
    PrintErrors(errors);
  }
  return errors.empty() ? 0 : 1;
}

// ---- many streams held against a learner process ------------------------------------------

int HoldMain(int streams, int batch) {
  absl::StatusOr<std::unique_ptr<TempDir>> dir = TempDir::Create("ubsrl_bench_hold");
  absl::StatusOr<std::unique_ptr<sim::Scenario>> scenario = sim::MakeScenario(kScenario);
  absl::StatusOr<std::unique_ptr<LearnerProcess>> started =
      dir.ok() ? LearnerProcess::Start(kScenario, (*dir)->path())
               : absl::StatusOr<std::unique_ptr<LearnerProcess>>(dir.status());
  if (!started.ok() || !scenario.ok()) {
    const absl::Status why = !started.ok() ? started.status() : scenario.status();
    absl::FPrintF(stderr, "ubsrl-bench-ingest: %s\n", why.ToString().c_str());
    return 1;
  }
  const int width = algo::TransitionLayout(trainer::EnvDimsOf((*scenario)->spec())).width;
  LearnerProcess& learner = **started;
  const int64_t rss_idle = MemoryBytes(learner.pid(), "VmRSS").value_or(0);
  v1::LearnerStatus last;
  const auto refresh = [&]() -> absl::Status {
    absl::StatusOr<v1::LearnerStatus> got = learner.Status();
    if (got.ok()) last = *std::move(got);
    return got.status();
  };
  absl::StatusOr<Phase> phase = RunPhase(
      learner.address(),
      {.transitions = [&]() -> absl::StatusOr<int64_t> {
         if (absl::Status s = refresh(); !s.ok()) return s;
         return last.ingest().transitions_stored();
       },
       .streams = [&] { return refresh().ok() ? last.actors_size() : 0; },
       .ready =
           [&] {
             return refresh().ok() && last.safe_store().size() >= last.safe_store().capacity();
           },
       .server_pid = learner.pid()},
      streams, batch, **dir, "hold");
  std::vector<std::string> errors;
  if (phase.ok()) {
    CheckLearner(
        [&] {
          if (absl::Status s = refresh(); !s.ok()) errors.push_back(s.ToString());
          return last.ingest();
        },
        *phase, &errors);
  }
  const absl::StatusOr<int64_t> peak = MemoryBytes(learner.pid(), "VmHWM");
  const int code = learner.Stop();
  if (!phase.ok() || !peak.ok()) {
    const absl::Status why = !phase.ok() ? phase.status() : peak.status();
    absl::FPrintF(stderr, "ubsrl-bench-ingest: %s\n", why.ToString().c_str());
    return 1;
  }
  if (code != 0) {
    errors.push_back(
        absl::StrFormat("ubsrl-learner exited with %d: %s", code, learner.child().LogTail()));
  }
  errors.insert(errors.end(), phase->errors.begin(), phase->errors.end());
  // What the stores' rows hold at the end (touched pages: a ring buffer fills in order).
  const int64_t store_rows = last.safe_store().size() + last.unsafe_store().size();
  const double store_mb = store_rows * width * sizeof(float) / 1e6;
  if (absl::GetFlag(FLAGS_json)) {
    absl::PrintF(
        "{\"cpu\": \"%s\", \"scenario\": \"%s\", \"width\": %d, \"streams\": %d, "
        "\"batch\": %d, \"seconds\": %.1f,\n \"learner\": %s,\n \"peak_rss_mb\": %.1f, "
        "\"idle_rss_mb\": %.1f, \"window_rss_mb\": [%.1f, %.1f], \"store_rows\": %d, "
        "\"store_rows_mb\": %.1f, \"errors\": %s}\n",
        absl::CEscape(CpuModel()), kScenario, width, streams, batch, absl::GetFlag(FLAGS_seconds),
        JsonPhase(*phase, width), *peak / 1e6, rss_idle / 1e6, phase->server_rss_start / 1e6,
        phase->server_rss_end / 1e6, store_rows, store_mb, JsonErrors(errors));
  } else {
    absl::PrintF(
        "%s\n%s: rows of %d floats, batches of %d, %d streams held %.1f s against "
        "ubsrl-learner (pid %d)\n",
        CpuModel().c_str(), kScenario, width, batch, streams, absl::GetFlag(FLAGS_seconds),
        learner.pid());
    absl::PrintF(
        "stored %.0f transitions/s (%.1f MB/s; %.0f/s while U_S first filled); "
        "learner CPU %.2f, streams CPU %.2f\n",
        phase->transitions_per_second, MegabytesPerSecond(phase->transitions_per_second, width),
        phase->fill_per_second, phase->server_cores, phase->streams_cores);
    absl::PrintF(
        "learner peak RSS (VmHWM) %.1f MB: %.1f MB idle before the streams, %.1f MB of "
        "store rows (%d rows) at the end; VmRSS %.1f MB as the window opened, %.1f MB "
        "as it closed\n",
        *peak / 1e6, rss_idle / 1e6, store_mb, store_rows, phase->server_rss_start / 1e6,
        phase->server_rss_end / 1e6);
    absl::PrintF("batches sent %d, acked %d\n", phase->batches_sent, phase->batches_acked);
    PrintErrors(errors);
  }
  return errors.empty() ? 0 : 1;
}

}  // namespace
}  // namespace ubsrl::learner::bench

int main(int argc, char** argv) {
  ubsrl::SetUpProcess();
  absl::SetProgramUsageMessage(
      "ubsrl-bench-ingest [--streams S] [--batch B] [--seconds T] [--json] | --hold-streams N");
  // Flag names may be spelled with '-' (--hold-streams), as the other ubsrl tools spell them.
  std::vector<std::string> args(argv, argv + argc);
  std::vector<char*> spelled;
  for (std::string& a : args) {
    if (a.size() > 2 && a.compare(0, 2, "--") == 0) {
      std::replace(a.begin() + 2, a.begin() + std::min(a.find('='), a.size()), '-', '_');
    }
    spelled.push_back(a.data());
  }
  absl::ParseCommandLine(argc, spelled.data());
  if (!absl::GetFlag(FLAGS_synthetic_actor).empty()) {
    return ubsrl::learner::bench::SyntheticActorMain();
  }
  const int streams = absl::GetFlag(FLAGS_streams), batch = absl::GetFlag(FLAGS_batch);
  const int hold = absl::GetFlag(FLAGS_hold_streams);
  if (streams < 1 || batch < 1 || batch > ubsrl::learner::BatchLimits().max_transitions ||
      hold < 0 || !(absl::GetFlag(FLAGS_seconds) > 0) || absl::GetFlag(FLAGS_warmup) < 0) {
    absl::FPrintF(stderr,
                  "ubsrl-bench-ingest: --streams >= 1, --batch in [1, %d], --hold-streams >= 0, "
                  "--seconds > 0 and --warmup >= 0\n",
                  ubsrl::learner::BatchLimits().max_transitions);
    return 2;
  }
  return hold > 0 ? ubsrl::learner::bench::HoldMain(hold, batch)
                  : ubsrl::learner::bench::CompareMain(streams, batch);
}
