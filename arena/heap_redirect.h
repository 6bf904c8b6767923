// HeapRedirect: while a scope is active on this thread, global operator new/delete are
// served from a fixed arena instead of the heap.
//
//   arena::Arena fcl_scratch(256 << 10, "fcl scratch");
//   {
//     arena::HeapRedirect redirect(fcl_scratch, "collide box-box");
//     fcl::collide(...);            // FCL's internal std::vectors land in fcl_scratch
//   }                               // the arena is released to where the scope began
//
// Why: third-party code (FCL's shape-shape collide) allocates small std::vectors on every
// call. This keeps the kitchen step free of real heap traffic without forking FCL.
// Rules: scopes nest; nothing allocated inside may outlive the scope (delete of arena
// memory is a no-op, so a late delete is harmless, but the bytes are reused). Direct
// malloc() calls are not redirected (libccd's EPA does that: keep EPA paths out).
#pragma once

#include <cstddef>

#include "arena/arena.h"

namespace arena {

class HeapRedirect {
 public:
  HeapRedirect(Arena& arena, const char* site);
  ~HeapRedirect();
  HeapRedirect(const HeapRedirect&) = delete;
  HeapRedirect& operator=(const HeapRedirect&) = delete;

 private:
  Arena& arena_;
  std::size_t mark_;
  const char* site_;
  HeapRedirect* outer_;
  friend void* redirected_new(std::size_t, std::size_t);
};

// Called by ~Arena: a destroyed arena's range no longer counts as redirect memory.
// (Arenas used for redirection are destroyed on the thread that used them.)
void forget_redirect_arena(const Arena* a);

// Number of operator-new requests served from redirect arenas on this thread (for tests).
std::size_t redirected_allocations();

}  // namespace arena
