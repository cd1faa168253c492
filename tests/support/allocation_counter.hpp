#pragma once
// Counts the allocations made by the threads that ask for it: operator new is replaced in
// allocation_counter.cpp, which a test that counts links (its own translation unit).

namespace fivebar::test {

/// From now on, this thread's allocations are counted.
void count_allocations_of_this_thread();
/// Allocations counted so far, on every counting thread.
long counted_allocations();

}  // namespace fivebar::test
