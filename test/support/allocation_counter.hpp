// Counts every global operator new of the test executable that links
// amc_test_allocation_counter, to prove that a hot path allocates nothing.
// Not available under AddressSanitizer, which owns operator new itself.
#pragma once

namespace amc::test {

// False in sanitizer builds: the counter is then not installed.
bool allocation_counting_available();
long allocations();

}  // namespace amc::test
