#pragma once
// Runs independent pieces of work on a few threads: body(i) for every i in
// [0, n), each exactly once, in no fixed order, on at most `threads`
// threads (the calling one among them). With threads <= 1 or n <= 1 it is
// a plain loop on the calling thread. Precondition: the bodies touch
// disjoint state (e.g. element i of a result vector and object i of a
// list); whatever is summed over i should be summed after the call, in
// index order, so results do not depend on the thread count. An exception
// thrown by a body is rethrown on the calling thread once every started
// body has finished (the first one thrown; the remaining indices are not
// started).
#include <functional>

namespace spine {

void ParallelFor(int n, int threads, const std::function<void(int)>& body);

/// The CPUs this process may run on (its affinity mask: what a Slurm
/// allocation or `taskset` leaves it), or the hardware's count where the
/// mask cannot be read; at least 1.
int AvailableCpus();

}  // namespace spine
