// Case executors: run a batch of configs and return their outcomes in order. The optimizer and
// the sweep only see this interface, so a distributed (MPI) back end can replace the thread pool
// without changing them.
#pragma once

#include <nlohmann/json.hpp>

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

#include "opt/case_runner.hpp"

namespace psos::opt {

/// Runs batches of independent cases.
class CaseExecutor {
 public:
  virtual ~CaseExecutor() = default;

  /// Runs every config and returns one outcome per config, in the same order, whatever order they
  /// ran in. One batch at a time (not re-entrant). Simulation failures are outcomes (ok=false). If `cancel` is given and becomes true,
  /// cases not yet started are not run and come back with `skipped` set. An InputError thrown by
  /// the runner is rethrown (the one of the lowest index) after the running cases have finished.
  virtual std::vector<CaseOutcome> run(const std::vector<nlohmann::json>& configs,
                                       const std::atomic<bool>* cancel = nullptr) = 0;

  /// How many cases run at the same time (to size batches and report progress).
  virtual int concurrency() const = 0;
};

/// Runs a case with `runner`, turning anything it throws except InputError into a failed outcome.
CaseOutcome run_case_guarded(const CaseRunner& runner, const nlohmann::json& config);

/// Runs the cases of a batch on `jobs` threads of this process (the calling thread is one of them;
/// jobs = 1 runs everything on the calling thread). Each case is a pure function of its config and
/// outcomes are collected by index, so results do not depend on `jobs`.
class ThreadPoolExecutor final : public CaseExecutor {
 public:
  ThreadPoolExecutor(CaseRunner runner, int jobs);
  ~ThreadPoolExecutor() override;
  ThreadPoolExecutor(const ThreadPoolExecutor&) = delete;
  ThreadPoolExecutor& operator=(const ThreadPoolExecutor&) = delete;

  std::vector<CaseOutcome> run(const std::vector<nlohmann::json>& configs,
                               const std::atomic<bool>* cancel = nullptr) override;
  int concurrency() const override { return jobs_; }

 private:
  void worker_loop();
  void drain();  // takes cases of the current batch until none is left

  CaseRunner runner_;
  int jobs_;
  std::vector<std::thread> workers_;
  std::mutex mutex_;
  std::condition_variable work_cv_;
  std::condition_variable done_cv_;
  std::uint64_t generation_ = 0;  // incremented for each batch
  int active_ = 0;                // workers still busy with the current batch
  bool shutdown_ = false;
  // The current batch (valid while a run() is in progress).
  const std::vector<nlohmann::json>* configs_ = nullptr;
  std::vector<CaseOutcome>* outcomes_ = nullptr;
  std::vector<std::exception_ptr>* errors_ = nullptr;
  const std::atomic<bool>* cancel_ = nullptr;
  std::atomic<std::size_t> next_{0};
};

}  // namespace psos::opt
