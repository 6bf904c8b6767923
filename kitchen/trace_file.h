// Trace files: a kitchen::Trace (kitchen/trace.h) as versioned, checksummed bytes, and the
// loader that validates every byte before a replay trusts it. Format: docs/formats.md "Trace".
//
//   kitchen::save_trace(t, "cook.trace");                   // writes cook.trace.tmp, renames
//   kitchen::Trace u;  std::string err;
//   if (!kitchen::load_trace("cook.trace", &u, &err)) ...   // bad bytes: false + one line
//   std::vector<std::uint8_t> b = kitchen::serialize_trace(t);   // the same bytes, in memory
//   kitchen::parse_trace(b.data(), b.size(), &u, &err);
//
// The header's codec (put_trace_header / get_trace_header) is shared with the training
// episode log (agent/episode_log.h), which embeds a trace header.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "engine/binary_io.h"
#include "kitchen/trace.h"

namespace kitchen {

// Trace files larger than this are refused before reading: kMaxTraceSteps records with a
// generous 1 KiB of delta each (a random-policy step changes ~100 bytes of Data).
inline constexpr std::uint64_t kMaxTraceFileBytes = 64ull << 20;

// Files. save_trace writes PATH.tmp then renames; throws std::runtime_error on I/O errors.
void save_trace(const Trace& t, const std::string& path);
// Parses and validates (magic, version, sizes against the caps before any allocation,
// checksum, delta runs, task/config ranges, and that the deltas rebuild states with the
// recorded hashes). On failure returns false and a one-line reason in *err.
bool parse_trace(const std::uint8_t* bytes, std::size_t size, Trace* out, std::string* err);
bool load_trace(const std::string& path, Trace* out, std::string* err);
std::vector<std::uint8_t> serialize_trace(const Trace& t);

// The header's byte codec, shared with the files that embed a trace header (the training
// episode log): config flags (the u32 after a format version: KitchenConfig settings added
// later, each a bit whose 0 is the older behaviour), then the header fields.
std::uint32_t trace_config_flags(const KitchenConfig& c);
bool apply_trace_config_flags(std::uint32_t flags, KitchenConfig* c, std::string* err);
void put_trace_header(engine::ByteWriter& w, const TraceHeader& h);
// Validates every field (layout hash, task, ranges, the producer's terminating NUL).
bool get_trace_header(engine::ByteReader& r, TraceHeader* h, std::string* err);
// Bytes put_trace_header writes.
std::size_t trace_header_bytes();

}  // namespace kitchen
