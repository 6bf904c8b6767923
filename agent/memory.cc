#include "agent/memory.h"

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstring>
#include <stdexcept>
#include <string>

#include "agent/serialize.h"
#include "engine/hash.h"

namespace agent {

namespace {

// The per-slot arrays in the order memory_save writes them, and their bytes per slot.
// obj_start is read apart by the section reader: the live records start at its first entry.
constexpr int kSlotArrays = 8;
constexpr int kObjStartArray = 2;

std::array<std::size_t, kSlotArrays> slot_strides(const MemoryLayout& l) {
  return {static_cast<std::size_t>(l.ego_bytes),
          sizeof(float) * kLocFloats,
          sizeof(std::uint64_t),
          1,
          1,
          1,
          sizeof(float),
          1};
}

std::array<void*, kSlotArrays> slot_bases(const ExperienceMemory& r) {
  return {r.ego, r.loc, r.obj_start, r.obj_count, r.act_type, r.act_target, r.reward, r.flags};
}

std::size_t frame_bytes(const MemoryLayout& l) {
  std::size_t n = 0;
  for (std::size_t s : slot_strides(l)) n += s;
  return n;
}

std::uint64_t record_bytes_of(const MemoryLayout& l) {
  const std::uint64_t n =
      static_cast<std::uint64_t>(l.patch_bytes) + (l.oracle ? sizeof(float) * kOracleFloats : 0);
  return n == 0 ? 1 : n;  // one placeholder byte keeps the record arithmetic uniform
}

void evict_oldest(ExperienceMemory& r) {
  if (r.flags[slot(r, r.tail)] & kValid) --r.valid;
  ++r.tail;
}

std::uint64_t push_frame(ExperienceMemory& r, const FrameView& f) {
  const int n = f.count;
  if (n < 0 || n > r.layout.max_objects)
    arena::throw_capacity("experience memory frame objects (MemoryLayout::max_objects)",
                          r.layout.max_objects);
  if (r.head - r.tail >= r.frames) evict_oldest(r);
  // object records are contiguous per frame: skip the ring's tail end when it is too short.
  // The skipped records stay inside the live range that memory_save writes and memory_hash
  // covers, so they are zeroed: every byte saved or hashed was written first, whatever the
  // allocator left there (and a rebuilt memory zeroes the same records).
  const std::uint64_t pos = r.obj_head % r.records;
  if (pos + static_cast<std::uint64_t>(n) > r.records) {
    std::memset(r.objs + pos * r.record_bytes, 0, (r.records - pos) * r.record_bytes);
    r.obj_head += r.records - pos;
  }
  while (r.tail < r.head &&
         r.obj_head + static_cast<std::uint64_t>(n) - r.obj_start[slot(r, r.tail)] > r.records) {
    evict_oldest(r);
    ++r.evicted_early;
  }
  const std::uint64_t seq = r.head;
  const std::uint32_t s = slot(r, seq);
  std::memcpy(r.ego + static_cast<std::size_t>(s) * r.layout.ego_bytes, f.ego,
              static_cast<std::size_t>(r.layout.ego_bytes));
  std::memcpy(r.loc + static_cast<std::size_t>(s) * kLocFloats, f.loc, sizeof(float) * kLocFloats);
  r.obj_start[s] = r.obj_head;
  r.obj_count[s] = static_cast<std::uint8_t>(n);
  r.act_type[s] = 0;
  r.act_target[s] = 0;
  r.reward[s] = 0;
  r.flags[s] = 0;
  std::uint8_t* rec = r.objs + (r.obj_head % r.records) * r.record_bytes;
  // a record without patch or oracle bytes still has its one placeholder byte saved
  if (r.layout.patch_bytes == 0 && !r.layout.oracle)
    std::memset(rec, 0, static_cast<std::size_t>(n) * r.record_bytes);
  for (int k = 0; k < n; ++k, rec += r.record_bytes) {
    if (r.layout.patch_bytes > 0)
      std::memcpy(rec, f.patches + static_cast<std::size_t>(k) * f.patch_stride,
                  static_cast<std::size_t>(r.layout.patch_bytes));
    if (r.layout.oracle)
      std::memcpy(rec + r.layout.patch_bytes,
                  reinterpret_cast<const std::uint8_t*>(f.oracle) +
                      static_cast<std::size_t>(k) * f.oracle_stride,
                  sizeof(float) * kOracleFloats);
  }
  r.obj_head += static_cast<std::uint64_t>(n);
  ++r.head;
  return seq;
}

}  // namespace

void memory_init(ExperienceMemory& r, const MemoryLayout& layout, std::uint32_t frames,
                 std::uint64_t records, const char* name) {
  if (frames < 2 || records < static_cast<std::uint64_t>(layout.max_objects))
    throw std::invalid_argument(std::string(name) + ": capacity too small");
  r.layout = layout;
  r.record_bytes = static_cast<int>(record_bytes_of(layout));
  r.frames = frames;
  r.records = records;
  if (layout.patch_bytes % 4 != 0)
    throw std::invalid_argument(
        "experience memory: patch bytes must be a multiple of 4 (float rows follow)");
  const std::size_t bytes = frames * frame_bytes(layout) +
                            records * static_cast<std::size_t>(r.record_bytes) + 10 * arena::kAlign;
  r.mem.init(bytes, name);
  r.ego = LK_ALLOC(r.mem, std::uint8_t, static_cast<std::size_t>(frames) * layout.ego_bytes);
  r.loc = LK_ALLOC(r.mem, float, static_cast<std::size_t>(frames) * kLocFloats);
  r.obj_start = LK_ALLOC(r.mem, std::uint64_t, frames);
  r.obj_count = LK_ALLOC(r.mem, std::uint8_t, frames);
  r.act_type = LK_ALLOC(r.mem, std::uint8_t, frames);
  r.act_target = LK_ALLOC(r.mem, std::uint8_t, frames);
  r.reward = LK_ALLOC(r.mem, float, frames);
  r.flags = LK_ALLOC(r.mem, std::uint8_t, frames);
  r.objs = LK_ALLOC(r.mem, std::uint8_t, records * static_cast<std::size_t>(r.record_bytes));
  memory_clear(r);
}

void memory_clear(ExperienceMemory& r) {
  r.head = r.tail = r.obj_head = r.valid = r.evicted_early = 0;
}

std::uint64_t memory_begin(ExperienceMemory& r, const FrameView& first) {
  return push_frame(r, first);
}

std::uint64_t memory_step(ExperienceMemory& r, std::uint8_t type, std::uint8_t target, float reward,
                          bool terminal, const FrameView& next) {
  if (r.head == r.tail) throw std::logic_error("memory_step before memory_begin");
  const std::uint64_t prev = r.head - 1;
  // push first: if pushing evicts `prev` (a ring of 1 frame) the transition is dropped
  const std::uint64_t seq = push_frame(r, next);
  if (prev >= r.tail) {
    const std::uint32_t s = slot(r, prev);
    r.act_type[s] = type;
    r.act_target[s] = target;
    r.reward[s] = reward;
    r.flags[s] = static_cast<std::uint8_t>(kValid | (terminal ? kTerminal : 0));
    ++r.valid;
  }
  return seq;
}

bool memory_sample(const ExperienceMemory& r, engine::Rng& rng, std::uint64_t* seq) {
  if (r.valid == 0) return false;
  const std::uint32_t live = static_cast<std::uint32_t>(r.head - r.tail);
  // rejection: invalid frames are one per episode (its last), so this ends in ~1 draw
  for (int tries = 0; tries < 4096; ++tries) {
    const std::uint64_t s = r.tail + rng.below(live);
    if (r.flags[slot(r, s)] & kValid) {
      *seq = s;
      return true;
    }
  }
  for (std::uint64_t s = r.tail; s < r.head; ++s) {  // pathological: almost nothing valid
    if (r.flags[slot(r, s)] & kValid) {
      *seq = s;
      return true;
    }
  }
  return false;
}

FrameView memory_frame(const ExperienceMemory& r, std::uint64_t seq) {
  const std::uint32_t s = slot(r, seq);
  FrameView f;
  f.ego = r.ego + static_cast<std::size_t>(s) * r.layout.ego_bytes;
  f.loc = r.loc + static_cast<std::size_t>(s) * kLocFloats;
  f.count = r.obj_count[s];
  const std::uint8_t* rec = r.objs + (r.obj_start[s] % r.records) * r.record_bytes;
  f.patches = r.layout.patch_bytes > 0 ? rec : nullptr;
  f.oracle = r.layout.oracle ? reinterpret_cast<const float*>(rec + r.layout.patch_bytes) : nullptr;
  f.patch_stride = r.record_bytes;
  f.oracle_stride = r.record_bytes;
  return f;
}

void memory_copy_episode(const ExperienceMemory& src, std::uint64_t from, ExperienceMemory& dst) {
  if (from < src.tail) from = src.tail;
  if (from >= src.head) return;
  memory_begin(dst, memory_frame(src, from));
  for (std::uint64_t s = from; s + 1 < src.head; ++s) {
    const std::uint32_t k = slot(src, s);
    if (!(src.flags[k] & kValid)) break;
    memory_step(dst, src.act_type[k], src.act_target[k], src.reward[k],
                (src.flags[k] & kTerminal) != 0, memory_frame(src, s + 1));
  }
}

bool memory_return_to_success(const ExperienceMemory& r, std::uint64_t seq, float gamma,
                              float* ret) {
  if (seq < r.tail) return false;
  double g = 0.0, discount = 1.0;  // in double: up to 500 terms
  for (std::uint64_t s = seq; s + 1 < r.head; ++s) {
    const std::uint32_t k = slot(r, s);
    if (!(r.flags[k] & kValid)) return false;
    g += discount * r.reward[k];
    if (r.flags[k] & kTerminal) {
      *ret = static_cast<float>(g);
      return true;
    }
    discount *= gamma;
  }
  return false;
}

namespace {

// Calls f(ptr, bytes) for the live part of a per-slot array of `stride` bytes per slot.
template <class F>
void live_slots(const ExperienceMemory& r, const void* base, std::size_t stride, F&& f) {
  const auto* b = static_cast<const std::uint8_t*>(base);
  std::uint64_t s = r.tail;
  while (s < r.head) {
    const std::uint32_t k = slot(r, s);
    const std::uint64_t run = std::min<std::uint64_t>(r.head - s, r.frames - k);
    f(b + k * stride, run * stride);
    s += run;
  }
}

template <class F>
void live_records(const ExperienceMemory& r, F&& f) {
  if (r.head == r.tail) return;
  std::uint64_t s = r.obj_start[slot(r, r.tail)];
  while (s < r.obj_head) {
    const std::uint64_t k = s % r.records;
    const std::uint64_t run = std::min<std::uint64_t>(r.obj_head - s, r.records - k);
    f(r.objs + k * r.record_bytes, run * r.record_bytes);
    s += run;
  }
}

template <class F>
void for_each_live(const ExperienceMemory& r, F&& f) {
  const auto bases = slot_bases(r);
  const auto strides = slot_strides(r.layout);
  for (int a = 0; a < kSlotArrays; ++a) live_slots(r, bases[a], strides[a], f);
  live_records(r, f);
}

// Reads one section as memory_save wrote it: into `into`'s buffers (whose layout and
// capacities the file must match), or, with into == nullptr, verified and discarded without
// sizing any buffer from the file.
void read_section(Reader& rd, ExperienceMemory* into) {
  MemoryLayout l;
  std::uint32_t frames = 0;
  std::uint64_t records = 0, head = 0, tail = 0, obj_head = 0, valid = 0, evicted = 0;
  rd.pod(&l);
  rd.pod(&frames);
  rd.pod(&records);
  if (into && (!(l == into->layout) || frames != into->frames || records != into->records))
    throw FormatError(rd.path() +
                      ": experience memory layout differs from this run's configuration");
  rd.pod(&head);
  rd.pod(&tail);
  rd.pod(&obj_head);
  rd.pod(&valid);
  rd.pod(&evicted);
  if (l.ego_bytes < 0 || l.patch_bytes < 0 || l.oracle > 1 || tail > head || head - tail > frames)
    throw FormatError(rd.path() + ": malformed experience memory counters");
  const std::uint64_t live = head - tail;
  if (live > rd.remaining() / frame_bytes(l)) throw FormatError(rd.path() + ": truncated file");
  if (into) {
    into->head = head;
    into->tail = tail;
    into->obj_head = obj_head;
    into->valid = valid;
    into->evicted_early = evicted;
  }
  std::uint8_t chunk[1 << 14];
  auto discard = [&](std::uint64_t n) {
    while (n > 0) {
      const std::size_t k = static_cast<std::size_t>(std::min<std::uint64_t>(n, sizeof chunk));
      rd.bytes(chunk, k);
      n -= k;
    }
  };
  auto read_into = [&](const void* p, std::size_t n) { rd.bytes(const_cast<void*>(p), n); };
  const auto strides = slot_strides(l);
  std::uint64_t first_record = 0;
  for (int a = 0; a < kSlotArrays; ++a) {
    if (into) {
      live_slots(*into, slot_bases(*into)[a], strides[a], read_into);
    } else if (a == kObjStartArray) {
      for (std::uint64_t k = 0; k < live; ++k) {
        std::uint64_t v = 0;
        rd.pod(&v);
        if (k == 0) first_record = v;
      }
    } else {
      discard(live * strides[a]);
    }
  }
  if (live == 0) return;
  if (into) first_record = into->obj_start[slot(*into, tail)];
  const std::uint64_t record_bytes = record_bytes_of(l);
  if (first_record > obj_head || obj_head - first_record > records ||
      obj_head - first_record > rd.remaining() / record_bytes)
    throw FormatError(rd.path() + ": malformed experience memory records");
  if (into)
    live_records(*into, read_into);
  else
    discard((obj_head - first_record) * record_bytes);
}

}  // namespace

void memory_save(const ExperienceMemory& r, Writer& w) {
  w.pod(r.layout);
  w.pod(r.frames);
  w.pod(r.records);
  w.pod(r.head);
  w.pod(r.tail);
  w.pod(r.obj_head);
  w.pod(r.valid);
  w.pod(r.evicted_early);
  for_each_live(r, [&](const void* p, std::size_t n) { w.bytes(p, n); });
}

void memory_load(ExperienceMemory& r, Reader& rd) {
  read_section(rd, &r);
}

void memory_skip(Reader& rd) {
  read_section(rd, nullptr);
}

std::uint64_t memory_hash(const ExperienceMemory& r) {
  engine::Hasher h;
  h.add_pod(r.head);
  h.add_pod(r.tail);
  h.add_pod(r.obj_head);
  h.add_pod(r.valid);
  for_each_live(r, [&](const void* p, std::size_t n) { h.add(p, n); });
  return h.finish();
}

}  // namespace agent
