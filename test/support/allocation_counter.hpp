// Counts every global operator new of the test executable that links
// amc_test_allocation_counter, to prove that a hot path allocates nothing.
#pragma once

namespace amc::test {

long allocations();

}  // namespace amc::test
