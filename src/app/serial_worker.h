#pragma once
// One background thread that runs jobs in the order they were posted: what
// lets `monitor` hand each volume sample's breath analysis, events and
// exports on, so that the next frames' volume is not held up behind them
// (the analysis of a 30 s window takes about 10 ms every 0.25 s of stream).
// A job's exception stops the worker; post() and drain() rethrow it from then on.
#include <condition_variable>
#include <deque>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>

namespace breathcam::app {

class SerialWorker {
 public:
  SerialWorker() : thread_([this] { loop(); }) {}
  /// Lets the job running finish and drops those still queued (call drain()
  /// first to have them run), then ends the thread.
  ~SerialWorker() {
    {
      std::lock_guard<std::mutex> lock(m_);
      stopping_ = true;
      jobs_.clear();
    }
    cv_.notify_all();
    thread_.join();
  }
  SerialWorker(const SerialWorker&) = delete;
  SerialWorker& operator=(const SerialWorker&) = delete;

  /// Queues a job after those posted before it. Rethrows a failed job's
  /// exception (that job's and every later one's work is not done).
  void post(std::function<void()> job) {
    {
      std::lock_guard<std::mutex> lock(m_);
      if (failure_) std::rethrow_exception(failure_);
      jobs_.push_back(std::move(job));
    }
    cv_.notify_all();
  }
  /// Returns once every job posted so far has run; rethrows a failed job's exception.
  void drain() {
    std::unique_lock<std::mutex> lock(m_);
    idle_.wait(lock, [this] { return (jobs_.empty() && !running_) || failure_; });
    if (failure_) std::rethrow_exception(failure_);
  }

 private:
  void loop() {
    std::unique_lock<std::mutex> lock(m_);
    for (;;) {
      cv_.wait(lock, [this] { return stopping_ || !jobs_.empty(); });
      if (stopping_) return;
      std::function<void()> job = std::move(jobs_.front());
      jobs_.pop_front();
      running_ = true;
      lock.unlock();
      std::exception_ptr e;
      try {
        job();
      } catch (...) {
        e = std::current_exception();
      }
      lock.lock();
      running_ = false;
      if (e) {
        failure_ = e;
        jobs_.clear();
      }
      if (jobs_.empty()) idle_.notify_all();
    }
  }

  std::mutex m_;
  std::condition_variable cv_, idle_;
  std::deque<std::function<void()>> jobs_;
  bool running_ = false, stopping_ = false;
  std::exception_ptr failure_;
  std::thread thread_;  // last: started once the rest is initialised
};

}  // namespace breathcam::app
