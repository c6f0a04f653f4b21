#pragma once
// Work split over the threads the INN's batched passes keep (CouplingInn::set_threads), for the
// serial parts of an evaluation around them, such as the distance queries of a fit.
#include <functional>

namespace sddt {

// Runs work(w) for w = 0 .. workers - 1: w = 0 on the calling thread, the others on the calling
// thread's kept pass workers (no thread is started per call; the pool keeps workers - 1 threads
// for the thread's lifetime). Returns when every call has returned and rethrows an exception one
// of them threw (work(0)'s when it threw). workers <= 1 runs work(0) here; a call made from inside
// work(0) (nested) runs its calls on the calling thread, one after the other.
void RunOnWorkers(int workers, const std::function<void(int)>& work);

}  // namespace sddt
