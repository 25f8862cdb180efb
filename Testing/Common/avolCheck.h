// avolCheck.h: CHECK for the VTK tests that use no test framework. A failed condition is
// reported with its line and counted in `failures` (one counter per test file), which the
// test's main function turns into its exit status.
#ifndef avolCheck_h
#define avolCheck_h

#include <iostream>

namespace
{
int failures = 0;
}

#define CHECK(condition)                                                                           \
  do                                                                                               \
  {                                                                                                \
    if (!(condition))                                                                              \
    {                                                                                              \
      std::cerr << "Check failed at line " << __LINE__ << ": " #condition << std::endl;            \
      ++failures;                                                                                  \
    }                                                                                              \
  } while (false)

#endif
