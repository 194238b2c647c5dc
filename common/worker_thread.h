// One long-lived thread that runs the same task each time it is started: the caller hands
// over with Start(), does its own share of the work, then Wait()s for the task to return.
// The handoff is one atomic word (C++20 atomic wait/notify, a futex on Linux): no mutex, no
// allocation per round, and the task's writes happen-before Wait() returns.
//
// Contract: Start() and Wait() alternate, from one owner thread (CHECKed); the task must
// not throw. The destructor waits for a running task, then stops and joins the thread.
// With `threaded` false no thread is made and Start() runs the task inline, so a caller
// gets the same results on one core (tests compare the two).
#ifndef UBSRL_COMMON_WORKER_THREAD_H_
#define UBSRL_COMMON_WORKER_THREAD_H_

#include <atomic>
#include <functional>
#include <thread>

namespace ubsrl {

class WorkerThread {
 public:
  WorkerThread(std::function<void()> task, bool threaded);
  ~WorkerThread();
  WorkerThread(const WorkerThread&) = delete;
  WorkerThread& operator=(const WorkerThread&) = delete;

  bool threaded() const { return thread_.joinable(); }
  // Begins one run of the task (on the worker thread, or inline when not threaded).
  void Start();
  // Returns once the run begun by the last Start() has finished.
  void Wait();

 private:
  enum State : int { kIdle, kRunning, kStopping };
  void Loop();

  std::function<void()> task_;
  std::atomic<int> state_{kIdle};
  bool started_ = false;  // owner-side: a Start() not yet matched by Wait()
  std::thread thread_;
};

}  // namespace ubsrl

#endif  // UBSRL_COMMON_WORKER_THREAD_H_
