#include "pass_workers.hpp"

#include <unistd.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <exception>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

namespace sddt::internal {
namespace {

// A worker spins this long for the next pass before it sleeps: the passes of one fit evaluation
// follow each other within microseconds, and the spin is short enough not to matter when the
// caller does serial work in between.
constexpr std::chrono::microseconds kSpin{50};

void Relax() {
#if defined(__x86_64__) || defined(__i386__)
  __builtin_ia32_pause();
#endif
}

class PassWorkers {
 public:
  PassWorkers() : pid_(getpid()) {}
  PassWorkers(const PassWorkers&) = delete;
  PassWorkers& operator=(const PassWorkers&) = delete;
  ~PassWorkers() {
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      stop_.store(true, std::memory_order_release);
    }
    wake_.notify_all();
    for (std::thread& t : threads_) t.join();
  }

  pid_t pid() const { return pid_; }

  void Run(int workers, const std::function<void(int)>& work) {
    while (static_cast<int>(threads_.size()) < workers - 1) {
      const int index = static_cast<int>(threads_.size()) + 1;
      threads_.emplace_back([this, index] { Loop(index); });
    }
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      work_ = &work;
      workers_ = workers;
      error_ = nullptr;
      // Every kept worker answers every pass, those not asked for without working: the next pass
      // then never starts while one of them still reads this one's work_ and workers_.
      remaining_.store(static_cast<int>(threads_.size()), std::memory_order_relaxed);
      generation_.fetch_add(1, std::memory_order_release);
    }
    wake_.notify_all();
    std::exception_ptr own;
    try {
      work(0);
    } catch (...) {
      own = std::current_exception();
    }
    while (remaining_.load(std::memory_order_acquire) > 0) Relax();
    if (own) std::rethrow_exception(own);
    if (error_) std::rethrow_exception(error_);
  }

 private:
  void Loop(int index) {
    std::uint64_t seen = 0;
    for (;;) {
      std::uint64_t now = generation_.load(std::memory_order_acquire);
      const auto until = std::chrono::steady_clock::now() + kSpin;
      while (now == seen && !stop_.load(std::memory_order_acquire) &&
             std::chrono::steady_clock::now() < until) {
        Relax();
        now = generation_.load(std::memory_order_acquire);
      }
      if (now == seen) {
        std::unique_lock<std::mutex> lock(mutex_);
        wake_.wait(lock, [&] {
          return stop_.load(std::memory_order_acquire) ||
                 generation_.load(std::memory_order_acquire) != seen;
        });
        now = generation_.load(std::memory_order_acquire);
      }
      if (stop_.load(std::memory_order_acquire)) return;
      seen = now;
      if (index < workers_) {
        try {
          (*work_)(index);
        } catch (...) {
          const std::lock_guard<std::mutex> lock(mutex_);
          if (!error_) error_ = std::current_exception();
        }
      }
      remaining_.fetch_sub(1, std::memory_order_release);
    }
  }

  const pid_t pid_;
  std::vector<std::thread> threads_;
  std::mutex mutex_;
  std::condition_variable wake_;
  std::atomic<std::uint64_t> generation_{0};
  std::atomic<int> remaining_{0};
  std::atomic<bool> stop_{false};
  // Written by the caller before generation_ moves on, read by the workers after they see it.
  const std::function<void(int)>* work_ = nullptr;
  int workers_ = 0;
  std::exception_ptr error_;
};

}  // namespace

void RunOnPassWorkers(int workers, const std::function<void(int)>& work) {
  if (workers <= 1) {
    work(0);
    return;
  }
  thread_local std::unique_ptr<PassWorkers> pool;
  if (pool && pool->pid() != getpid()) {
    // A forked child has the parent's pool but none of its threads: leave it, never join them.
    static_cast<void>(pool.release());
  }
  if (!pool) pool = std::make_unique<PassWorkers>();
  pool->Run(workers, work);
}

}  // namespace sddt::internal
