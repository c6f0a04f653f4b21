#include "pass_workers.hpp"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

#include "sddt/parallel.hpp"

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
      // A new worker waits for the next pass, not for the first one: only this thread moves
      // generation_, so its value now is the one the worker must see change.
      const int index = static_cast<int>(threads_.size()) + 1;
      const std::uint64_t start = generation_.load(std::memory_order_relaxed);
      threads_.emplace_back([this, index, start] { Loop(index, start); });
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
    // Workers woken from their sleep take tens of microseconds; past the spin, give the core
    // away in case one of them waits for it.
    const auto until = std::chrono::steady_clock::now() + kSpin;
    while (remaining_.load(std::memory_order_acquire) > 0) {
      if (std::chrono::steady_clock::now() < until) {
        Relax();
      } else {
        std::this_thread::yield();
      }
    }
    if (own) std::rethrow_exception(own);
    if (error_) std::rethrow_exception(error_);
  }

 private:
  void Loop(int index, std::uint64_t seen) {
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
  // A call from inside work(0) of this thread's own pass would hand its work to the workers that
  // are still in the outer pass: it runs its calls here, one after the other, instead.
  thread_local bool in_pass = false;
  if (workers <= 1 || in_pass) {
    std::exception_ptr first;
    for (int w = 0; w < std::max(1, workers); ++w) {
      try {
        work(w);
      } catch (...) {
        if (!first) first = std::current_exception();
      }
    }
    if (first) std::rethrow_exception(first);
    return;
  }
  // A forked child has the parent's pool but none of its threads: it leaves that pool alone
  // (never joins those threads, not even at exit) and makes its own.
  struct Holder {
    PassWorkers* pool = nullptr;
    ~Holder() {
      if (pool && pool->pid() == getpid()) delete pool;
    }
  };
  thread_local Holder holder;
  if (holder.pool && holder.pool->pid() != getpid()) holder.pool = nullptr;
  if (!holder.pool) holder.pool = new PassWorkers();
  struct InPass {
    bool& flag;
    explicit InPass(bool& f) : flag(f) { flag = true; }
    ~InPass() { flag = false; }
  } mark(in_pass);
  holder.pool->Run(workers, work);
}

}  // namespace sddt::internal

namespace sddt {

void RunOnWorkers(int workers, const std::function<void(int)>& work) {
  internal::RunOnPassWorkers(workers, work);
}

}  // namespace sddt
