// SpareThreads: threads that take the second half of a search while they
// are idle, so that one search uses two cores when the machine has them
// free. When every spare thread is busy the caller runs both halves itself:
// what a search finds never depends on the load, only how soon.
//
// Two ways to hand work over: RunPair, one pair of long halves (a wake-up
// of tens of microseconds each); and a Lease, a spare thread lent to one
// search for a while and waiting spinning, so that Split can hand it halves
// of a few microseconds (the distances of one node of a pre-filter walk).
//
// Thread-safe.
#ifndef RADISH_INDEX_SEARCH_SPARE_THREADS_H_
#define RADISH_INDEX_SEARCH_SPARE_THREADS_H_

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <deque>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

#include "absl/functional/function_ref.h"

namespace radish::index {

class SpareThreads {
 public:
  // `threads` spare threads (0: none, RunPair runs both on the caller).
  explicit SpareThreads(size_t threads);
  ~SpareThreads();  // waits for the halves in hand, then joins

  SpareThreads(const SpareThreads&) = delete;
  SpareThreads& operator=(const SpareThreads&) = delete;

  // Runs first() on this thread, and second() on an idle spare thread if
  // there is one now, else on this thread after first(); returns when both
  // are done. The two must not depend on each other's progress. Under a
  // Lease that has a thread, second() goes to that thread (Split).
  void RunPair(absl::FunctionRef<void()> first,
               absl::FunctionRef<void()> second);

  // How many halves went to a spare thread so far (for tests and benches).
  size_t handed() const;

  // While one lives, RunPair on this thread keeps both halves here: for
  // work that already keeps every core busy (the context radii), where a
  // spare thread would only compete with it. Nestable.
  class KeepHalvesHere {
   public:
    KeepHalvesHere() {
      if (keep_here_++ == 0) busy_.fetch_add(1);
    }
    ~KeepHalvesHere() {
      if (--keep_here_ == 0) busy_.fetch_sub(1);
    }
    KeepHalvesHere(const KeepHalvesHere&) = delete;
    KeepHalvesHere& operator=(const KeepHalvesHere&) = delete;
  };

  // While one lives, a spare thread of `pool` serves this thread's Split()
  // calls, waiting spinning between them. It is lent only when that leaves
  // no search short of a core: a spare thread is idle, this thread keeps no
  // halves here, and the searching threads (those holding or asking for a
  // lease, and those keeping their halves here) and the threads lent
  // together number fewer than the cores (the pool's threads and one).
  // The thread goes back as soon as another search makes them too many,
  // and Split() then runs both halves here. A lease inside another on one
  // thread lends nothing more: it shares the outer one's thread.
  class Lease {
   public:
    explicit Lease(SpareThreads& pool = ForSearches());
    ~Lease();
    Lease(const Lease&) = delete;
    Lease& operator=(const Lease&) = delete;

    // Whether a thread was lent (it may not have arrived yet, or left), to
    // this lease or the outer one it shares.
    bool lent() const { return slot_ != nullptr; }

   private:
    friend class SpareThreads;
    struct Slot;

    std::shared_ptr<Slot> slot_;
    Lease* outer_;
    bool counted_;  // in busy_
  };

  // part(0, n / 2) on this thread and part(n / 2, n) on the thread this
  // thread's Lease has lent, when it is waiting now (and no KeepHalvesHere
  // lives on this thread); else part(0, n) here.
  // Returns when both are done. The halves must not depend on each other.
  static void Split(size_t n, absl::FunctionRef<void(size_t, size_t)> part);

  // How many Split() halves a lent thread took so far (tests, benches).
  static size_t split_handed();

  // Whether leases lend threads at all (default true); process-wide, for
  // benches that compare a search with and without (leases made after).
  static void SetLending(bool lend);

  // The process's searches': one spare thread fewer than the cores, made
  // on first use and kept until the process ends.
  static SpareThreads& ForSearches();

 private:
  struct Half {
    absl::FunctionRef<void()> run;
    bool done = false;
    // A lease's serving loop owns itself (nobody waits for it): released
    // once it has run.
    std::shared_ptr<void> self;
  };

  // How long a thread back from a lease waits spinning for the next one
  // before it sleeps: searches one after another find it awake, and waking
  // a sleeping thread took 30 us to 7 ms on a virtual machine
  // (docs/performance.md).
  static constexpr std::chrono::microseconds kLinger{3000};

  void Work();
  // Spins until a lease is pushed after `seen`, kLinger passes, or a lent
  // thread would have no core.
  void Linger(size_t seen) const;
  // Searching threads and threads lent, and the cores (the pool's threads
  // and the caller's).
  int BusyCores() const;
  int Cores() const;
  // Whether one more lent thread would still have a core of its own.
  bool CoreFree() const { return BusyCores() < Cores(); }
  // Whether searches and lent threads together outnumber the cores.
  bool Crowded() const { return BusyCores() > Cores(); }

  static thread_local int keep_here_;
  static thread_local Lease* lease_;
  // Threads searching (holding or asking for a Lease, or keeping halves
  // here), process-wide.
  static std::atomic<int> busy_;
  static std::atomic<size_t> split_handed_;
  static std::atomic<bool> lending_;
  std::atomic<int> lent_{0};
  std::atomic<size_t> pushed_{0};  // leases pushed to pending_, ever

  mutable std::mutex mu_;
  std::condition_variable work_;  // a half waits, or stop_
  std::condition_variable done_;  // a half is done
  std::deque<Half*> pending_;     // guarded by mu_
  size_t idle_ = 0;               // guarded by mu_
  size_t handed_ = 0;             // guarded by mu_
  bool stop_ = false;             // guarded by mu_
  std::vector<std::thread> threads_;
};

}  // namespace radish::index

#endif  // RADISH_INDEX_SEARCH_SPARE_THREADS_H_
