#pragma once
// Worker threads kept between the INN's batched passes (internal to sddt::core). A fit makes
// thousands of passes of well under a millisecond each; starting and joining a thread for every
// pass cost about 50 us here, waking a sleeping one about 25 us, handing work to one that is
// still spinning about 1 us. Each calling thread has its own workers, so concurrent fits (Python
// threads) never wait on each other.
#include <functional>

namespace sddt::internal {

// Runs work(w) for w = 0 .. workers - 1, w = 0 on the calling thread, the others on this thread's
// kept workers (started on first use, more when asked for more, kept for the thread's lifetime);
// returns when every call has returned, rethrowing an exception one of them threw (work(0)'s
// when it threw). A call made from inside work(0) runs its calls on the calling thread in turn.
// After a fork the child starts workers of its own.
void RunOnPassWorkers(int workers, const std::function<void(int)>& work);

}  // namespace sddt::internal
