// Happens-before edges for ThreadSanitizer where the synchronisation lives in
// a library that is not built with -fsanitize=thread (oneTBB's fork and join
// of a parallel_for run inside libtbb.so, so TSan cannot see them). In other
// builds these are empty.
#pragma once

#if defined(__SANITIZE_THREAD__)
#define PV_TSAN_ENABLED 1
#elif defined(__has_feature)
#if __has_feature(thread_sanitizer)
#define PV_TSAN_ENABLED 1
#endif
#endif

#if defined(PV_TSAN_ENABLED)
extern "C" void __tsan_acquire(void* addr);
extern "C" void __tsan_release(void* addr);
#endif

#include <tbb/parallel_for.h>

namespace pv {

// release(token) on one thread, then acquire(token) on another: everything
// the first did before release happens before what the second does after.
inline void tsan_release(const void* token) {
#if defined(PV_TSAN_ENABLED)
  __tsan_release(const_cast<void*>(token));
#else
  (void)token;
#endif
}
inline void tsan_acquire(const void* token) {
#if defined(PV_TSAN_ENABLED)
  __tsan_acquire(const_cast<void*>(token));
#else
  (void)token;
#endif
}

// tbb::parallel_for(begin, end, body) with its fork and join made visible:
// what the caller wrote before is seen by every body(i), and what the bodies
// wrote is seen by the caller after. For loops whose bodies write results
// the caller then reads (the loader's chunks, the coat tables).
template <class Index, class Body>
void parallel_for_index(Index begin, Index end, const Body& body) {
  const char fork_token = 0, join_token = 0;
  tsan_release(&fork_token);
  tbb::parallel_for(begin, end, [&](Index i) {
    tsan_acquire(&fork_token);
    body(i);
    tsan_release(&join_token);
  });
  tsan_acquire(&join_token);
}

}  // namespace pv
