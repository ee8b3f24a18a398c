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

}  // namespace pv
