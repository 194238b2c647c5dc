#include "common/worker_thread.h"

#include <utility>

#include "common/check.h"

namespace ubsrl {

WorkerThread::WorkerThread(std::function<void()> task, bool threaded) : task_(std::move(task)) {
  if (threaded) thread_ = std::thread([this] { Loop(); });
}

WorkerThread::~WorkerThread() {
  if (started_) Wait();
  if (!thread_.joinable()) return;
  state_.store(kStopping);
  state_.notify_one();
  thread_.join();
}

void WorkerThread::Start() {
  UBSRL_CHECK(!started_, "WorkerThread::Start() twice without Wait()");
  started_ = true;
  if (!thread_.joinable()) {
    task_();
    return;
  }
  state_.store(kRunning);
  state_.notify_one();
}

void WorkerThread::Wait() {
  UBSRL_CHECK(started_, "WorkerThread::Wait() without Start()");
  started_ = false;
  if (!thread_.joinable()) return;
  // Blocks while the word still says kRunning; the worker's store of kIdle releases the
  // task's writes to this thread.
  for (int s = state_.load(); s == kRunning; s = state_.load()) state_.wait(kRunning);
}

void WorkerThread::Loop() {
  for (;;) {
    state_.wait(kIdle);
    const int s = state_.load();
    if (s == kStopping) return;
    if (s != kRunning) continue;
    task_();
    state_.store(kIdle);
    state_.notify_one();
  }
}

}  // namespace ubsrl
