#pragma once

// Cyclone DDS orders what it hands from thread to thread (a serdata by its atomic reference count,
// a listener's argument by its listener lock); both live in libddsc, which is not built with
// ThreadSanitizer, so TSan would report the fields written on one thread and read or freed on
// another as races. Under TSan these annotations state the order Cyclone guarantees; elsewhere
// they compile to nothing.

#if defined(__SANITIZE_THREAD__)
#define FIVEBAR_THREAD_SANITIZER 1
#elif defined(__has_feature)
#if __has_feature(thread_sanitizer)
#define FIVEBAR_THREAD_SANITIZER 1
#endif
#endif

#ifdef FIVEBAR_THREAD_SANITIZER
#include <sanitizer/tsan_interface.h>
#endif

namespace fivebar::dds {

/// What was written to *object so far is seen by the thread Cyclone hands object to next.
inline void handed_to_cyclone([[maybe_unused]] const void* object) noexcept {
#ifdef FIVEBAR_THREAD_SANITIZER
  __tsan_release(const_cast<void*>(object));
#endif
}
/// Sees what every thread Cyclone handed object to wrote before it was handed back.
inline void taken_from_cyclone([[maybe_unused]] const void* object) noexcept {
#ifdef FIVEBAR_THREAD_SANITIZER
  __tsan_acquire(const_cast<void*>(object));
#endif
}

/// One call from Cyclone on object (a serdata operation, a listener callback): taken on entry,
/// handed back on return.
class CycloneCall {
 public:
  explicit CycloneCall(const void* object) noexcept : object_(object) {
    taken_from_cyclone(object_);
  }
  ~CycloneCall() { handed_to_cyclone(object_); }
  CycloneCall(const CycloneCall&) = delete;
  CycloneCall& operator=(const CycloneCall&) = delete;

 private:
  const void* object_;
};

}  // namespace fivebar::dds
