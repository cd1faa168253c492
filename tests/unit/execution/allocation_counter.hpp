#pragma once
// Counts the allocations made by the threads that ask for it (operator new replaced in
// allocation_counter.cpp, a translation unit of its own).

namespace fivebar::test {

/// From now on, this thread's allocations are counted.
void count_allocations_of_this_thread();
/// Allocations counted so far.
long counted_allocations();

}  // namespace fivebar::test
