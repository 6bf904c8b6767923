#include "arena/arena.h"

#include <cstdlib>
#include <cstring>
#include <new>
#include <utility>

#include "arena/heap_redirect.h"

namespace arena {

namespace {
std::size_t round_up(std::size_t n, std::size_t a) {
  return (n + a - 1) & ~(a - 1);
}
}  // namespace

Arena::~Arena() {
  forget_redirect_arena(this);
  std::free(base_);
}

Arena::Arena(Arena&& o) noexcept
    : base_(std::exchange(o.base_, nullptr)),
      capacity_(std::exchange(o.capacity_, 0)),
      used_(std::exchange(o.used_, 0)),
      high_water_(std::exchange(o.high_water_, 0)),
      name_(o.name_) {}

Arena& Arena::operator=(Arena&& o) noexcept {
  if (this != &o) {
    forget_redirect_arena(this);
    std::free(base_);
    base_ = std::exchange(o.base_, nullptr);
    capacity_ = std::exchange(o.capacity_, 0);
    used_ = std::exchange(o.used_, 0);
    high_water_ = std::exchange(o.high_water_, 0);
    name_ = o.name_;
  }
  return *this;
}

void Arena::init(std::size_t capacity, const char* name) {
  std::free(base_);
  name_ = name;
  capacity_ = round_up(capacity == 0 ? kAlign : capacity, kAlign);
  base_ = static_cast<unsigned char*>(std::aligned_alloc(kAlign, capacity_));
  if (base_ == nullptr) throw std::bad_alloc();
  used_ = 0;
  high_water_ = 0;
}

void* Arena::alloc(std::size_t bytes, std::size_t align, AllocSite site) {
  if (align == 0 || (align & (align - 1)) != 0 || align > kAlign) align = kAlign;
  const std::size_t start = round_up(used_, align);
  const std::size_t size = bytes == 0 ? 0 : bytes;
  if (base_ == nullptr || start > capacity_ || size > capacity_ - start) {
    throw ArenaOverflow("arena '" + std::string(name_) + "' overflow at " + site.file + ":" +
                        std::to_string(site.line) + " (" + site.what + "): requested " +
                        std::to_string(bytes) + " bytes with " + std::to_string(used_) + " of " +
                        std::to_string(capacity_) + " in use");
  }
  used_ = start + size;
  if (used_ > high_water_) high_water_ = used_;
  return base_ + start;
}

void Arena::release(std::size_t mark) {
  if (mark > used_) {
    throw ArenaOverflow("arena '" + std::string(name_) + "': release to mark " +
                        std::to_string(mark) + " above current use " + std::to_string(used_) +
                        " (marks released out of order)");
  }
  used_ = mark;
}

void Arena::zero(void* p, std::size_t bytes) {
  std::memset(p, 0, bytes);
}

void throw_capacity(const char* what, std::size_t capacity) {
  throw CapacityError(std::string("capacity exceeded: ") + what + " holds at most " +
                      std::to_string(capacity));
}

}  // namespace arena
