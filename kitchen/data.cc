// Data field-list machinery: clear, hash and the field-level diff, all from LK_*_FIELDS.
#include "kitchen/data.h"

#include <cstdio>
#include <cstring>

#include "engine/hash.h"

namespace kitchen {

static_assert(std::is_trivially_copyable_v<Data>, "Data must stay plain data");

void clear(Data& d) {
  std::memset(static_cast<void*>(&d), 0, sizeof(Data));
}

std::uint64_t hash(const Data& d) {
  engine::Hasher h;
#define LK_X(name, T) h.add(d.name, sizeof(d.name));
  LK_OBJECT_FIELDS(LK_X)
#undef LK_X
#define LK_X(name, T) h.add(&d.name, sizeof(d.name));
  LK_SCALAR_FIELDS(LK_X)
#undef LK_X
  return h.finish();
}

int diff_fields(const Data& a, const Data& b, DiffCallback f, void* ctx) {
  int n = 0;
#define LK_X(name, T)                                          \
  for (int i = 0; i < kMaxObjects; ++i)                        \
    if (std::memcmp(&a.name[i], &b.name[i], sizeof(T)) != 0) { \
      ++n;                                                     \
      if (f != nullptr) f(ctx, #name, i);                      \
    }
  LK_OBJECT_FIELDS(LK_X)
#undef LK_X
#define LK_X(name, T)                                  \
  if (std::memcmp(&a.name, &b.name, sizeof(T)) != 0) { \
    ++n;                                               \
    if (f != nullptr) f(ctx, #name, -1);               \
  }
  LK_SCALAR_FIELDS(LK_X)
#undef LK_X
  return n;
}

const char* first_difference(const Data& a, const Data& b, char* buf, int buf_size) {
  struct Ctx {
    char* buf;
    int size;
    bool found;
  } c{buf, buf_size, false};
  if (buf_size > 0) buf[0] = '\0';
  diff_fields(
      a, b,
      [](void* p, const char* field, int index) {
        Ctx* c = static_cast<Ctx*>(p);
        if (c->found || c->size <= 0) return;
        c->found = true;
        if (index >= 0)
          std::snprintf(c->buf, static_cast<std::size_t>(c->size), "%s[%d]", field, index);
        else
          std::snprintf(c->buf, static_cast<std::size_t>(c->size), "%s", field);
      },
      &c);
  return buf;
}

}  // namespace kitchen
