// The core's parallel loops. Over oneTBB, except under ThreadSanitizer:
// oneTBB hands its task objects (with the loop body's closure and range in
// them) from thread to thread inside libtbb.so, which is not built with
// -fsanitize=thread, so TSan would report every read of a task as a race.
// There the same loops run on plain threads that take indices from one
// counter, whose start and join TSan sees; the bodies, our code, stay
// checked. The images do not depend on which thread runs which index.
#pragma once

#if defined(__SANITIZE_THREAD__)
#define PV_TSAN_ENABLED 1
#elif defined(__has_feature)
#if __has_feature(thread_sanitizer)
#define PV_TSAN_ENABLED 1
#endif
#endif

#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#if defined(PV_TSAN_ENABLED)
#include <sanitizer/tsan_interface.h>

#include <atomic>
#include <thread>
#include <vector>
#endif

namespace pv {

// A hand-over that a library makes where TSan cannot see it, told to TSan:
// release on the thread that wrote, acquire on the one that goes on to read
// or free (nothing outside TSan). Embree runs our build-progress callback on
// its TBB workers and joins them inside rtcCommitScene.
inline void tsan_release([[maybe_unused]] void* p) {
#if defined(PV_TSAN_ENABLED)
  __tsan_release(p);
#endif
}
inline void tsan_acquire([[maybe_unused]] void* p) {
#if defined(PV_TSAN_ENABLED)
  __tsan_acquire(p);
#endif
}

// body(i) for every i in [begin, end), at most `threads` at once, one index
// at a time (no grain: each index is a unit of work, e.g. a tile).
template <class Index, class Body>
void parallel_for_index(tbb::task_arena& arena, Index begin, Index end, const Body& body) {
#if defined(PV_TSAN_ENABLED)
  std::atomic<Index> next{begin};
  auto work = [&] {
    for (Index i; (i = next.fetch_add(1)) < end;) body(i);
  };
  std::vector<std::thread> helpers;
  for (int t = 1; t < arena.max_concurrency(); ++t) helpers.emplace_back(work);
  work();
  for (std::thread& h : helpers) h.join();
#else
  arena.execute([&] { tbb::parallel_for(begin, end, Index(1), body, tbb::simple_partitioner()); });
#endif
}

// The same on all of oneTBB's threads.
template <class Index, class Body>
void parallel_for_index(Index begin, Index end, const Body& body) {
#if defined(PV_TSAN_ENABLED)
  tbb::task_arena arena;
  parallel_for_index(arena, begin, end, body);
#else
  tbb::parallel_for(begin, end, body);
#endif
}

}  // namespace pv
