#pragma once
// FUZZ_CHECK(cond): an invariant of a fuzz harness. On failure it prints the condition and aborts, which
// libFuzzer reports as a crash and saves the input as crash-<sha1> (docs/fuzzing.md).

#include <cstdio>
#include <cstdlib>

#define FUZZ_CHECK(cond)                                                                \
  do {                                                                                  \
    if (!(cond)) {                                                                      \
      std::fprintf(stderr, "%s:%d: invariant failed: %s\n", __FILE__, __LINE__, #cond); \
      std::abort();                                                                     \
    }                                                                                   \
  } while (0)
