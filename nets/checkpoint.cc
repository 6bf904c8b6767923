#include "nets/checkpoint.h"

#include <cstdio>
#include <cstring>
#include <vector>

#include "engine/fingerprint.h"
#include "engine/hash.h"

namespace nets {

namespace {

constexpr char kMagic[8] = {'L', 'K', 'C', 'K', 'P', 'T', '0', '1'};

struct Header {
  char magic[8];
  std::uint32_t version;
  std::uint32_t n_sets;
  std::uint64_t file_size;    // whole file, checksum included
  std::uint64_t fingerprint;  // engine::build_fingerprint().hash
  std::uint64_t layout;       // layouts of the structs below
  std::uint64_t config_hash;
  std::uint32_t n_rngs;
  std::uint32_t reserved;
  CheckpointCounters counters;
};

struct SetHeader {
  char name[32];
  std::uint64_t total;        // floats per array
  std::uint64_t tensor_hash;  // names, offsets and sizes of the tensors
  std::uint32_t has_adam;
  std::uint32_t reserved;
  AdamState adam;
};

std::uint64_t struct_layout() {
  const engine::LayoutItem items[] = {LK_LAYOUT(Header), LK_LAYOUT(SetHeader), LK_LAYOUT(AdamState),
                                      LK_LAYOUT(CheckpointCounters), LK_LAYOUT(engine::Rng)};
  return engine::layout_hash(items, sizeof items / sizeof items[0]);
}

std::uint64_t tensor_hash(const Params& p) {
  engine::Hasher h;
  for (const ParamInfo& t : p.tensors) {
    h.add(t.name, std::strlen(t.name));
    h.add_pod(t.ref);
  }
  return h.finish();
}

std::uint64_t expected_size(const CheckpointView& v) {
  std::uint64_t n = sizeof(Header);
  for (const CheckpointSet& s : v.sets) n += sizeof(SetHeader) + 3 * s.params->total * 4;
  return n + v.rngs.size() * sizeof(engine::Rng) + 8;
}

void append(std::vector<unsigned char>& buf, const void* p, std::size_t n) {
  const auto* c = static_cast<const unsigned char*>(p);
  buf.insert(buf.end(), c, c + n);
}

[[noreturn]] void fail(const std::string& path, const std::string& why) {
  throw CheckpointError("checkpoint " + path + ": " + why);
}

}  // namespace

void save_checkpoint(const std::string& path, const CheckpointView& v) {
  std::vector<unsigned char> buf;
  buf.reserve(expected_size(v));
  Header h{};
  std::memcpy(h.magic, kMagic, 8);
  h.version = kCheckpointVersion;
  h.n_sets = static_cast<std::uint32_t>(v.sets.size());
  h.file_size = expected_size(v);
  h.fingerprint = engine::build_fingerprint().hash;
  h.layout = struct_layout();
  h.config_hash = v.config_hash;
  h.n_rngs = static_cast<std::uint32_t>(v.rngs.size());
  h.counters = v.counters;
  append(buf, &h, sizeof h);
  for (const CheckpointSet& s : v.sets) {
    SetHeader sh{};
    std::snprintf(sh.name, sizeof sh.name, "%s", s.name);
    sh.total = s.params->total;
    sh.tensor_hash = tensor_hash(*s.params);
    sh.has_adam = s.adam != nullptr;
    if (s.adam != nullptr) sh.adam = *s.adam;
    append(buf, &sh, sizeof sh);
    append(buf, s.params->w, s.params->total * 4);
    append(buf, s.params->m, s.params->total * 4);
    append(buf, s.params->v, s.params->total * 4);
  }
  for (const engine::Rng* r : v.rngs) append(buf, r->s, sizeof r->s);
  const std::uint64_t sum = engine::hash_bytes(buf.data(), buf.size());
  append(buf, &sum, 8);

  const std::string tmp = path + ".tmp";
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  if (f == nullptr) fail(path, "cannot open " + tmp + " for writing");
  const bool ok = std::fwrite(buf.data(), 1, buf.size(), f) == buf.size();
  if (std::fclose(f) != 0 || !ok) {
    std::remove(tmp.c_str());
    fail(path, "write failed");
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    std::remove(tmp.c_str());
    fail(path, "cannot rename " + tmp);
  }
}

void load_checkpoint(const std::string& path, CheckpointView& v) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (f == nullptr) fail(path, "cannot open");
  std::vector<unsigned char> buf;
  unsigned char chunk[1 << 16];
  std::size_t got;
  while ((got = std::fread(chunk, 1, sizeof chunk, f)) > 0)
    buf.insert(buf.end(), chunk, chunk + got);
  std::fclose(f);

  Header h{};
  if (buf.size() < sizeof(Header)) {
    if (buf.size() >= 8 && std::memcmp(buf.data(), kMagic, 8) != 0)
      fail(path, "not a loadkit checkpoint");
    fail(path, "truncated (" + std::to_string(buf.size()) + " bytes)");
  }
  std::memcpy(&h, buf.data(), sizeof h);
  if (std::memcmp(h.magic, kMagic, 8) != 0) fail(path, "not a loadkit checkpoint");
  if (buf.size() < h.file_size)
    fail(path, "truncated (" + std::to_string(buf.size()) + " of " + std::to_string(h.file_size) +
                   " bytes)");
  if (buf.size() != h.file_size)
    fail(path, "size " + std::to_string(buf.size()) + " does not match its header (" +
                   std::to_string(h.file_size) + ")");
  std::uint64_t stored;
  std::memcpy(&stored, buf.data() + buf.size() - 8, 8);
  if (engine::hash_bytes(buf.data(), buf.size() - 8) != stored)
    fail(path, "checksum mismatch (file corrupted)");
  if (h.version != kCheckpointVersion)
    fail(path, "version " + std::to_string(h.version) + " not supported (expected " +
                   std::to_string(kCheckpointVersion) + ")");
  if (h.fingerprint != engine::build_fingerprint().hash || h.layout != struct_layout())
    fail(path, "written by a different build (fingerprint " + engine::hex64(h.fingerprint) +
                   ", this binary " + engine::hex64(engine::build_fingerprint().hash) + ")");
  if (h.config_hash != v.config_hash) fail(path, "network configuration differs");
  if (h.n_sets != v.sets.size() || h.n_rngs != v.rngs.size() || h.file_size != expected_size(v))
    fail(path, "holds " + std::to_string(h.n_sets) + " parameter sets and " +
                   std::to_string(h.n_rngs) + " RNGs; expected " + std::to_string(v.sets.size()) +
                   " and " + std::to_string(v.rngs.size()));
  // validate every set before copying anything
  std::size_t off = sizeof(Header);
  for (const CheckpointSet& s : v.sets) {
    SetHeader sh;
    std::memcpy(&sh, buf.data() + off, sizeof sh);
    sh.name[sizeof sh.name - 1] = '\0';
    if (sh.total != s.params->total || sh.tensor_hash != tensor_hash(*s.params))
      fail(path, std::string("parameter set '") + sh.name + "' has a different tensor layout");
    if ((sh.has_adam != 0) != (s.adam != nullptr))
      fail(path, std::string("parameter set '") + sh.name + "' optimizer state presence differs");
    off += sizeof sh + 3 * sh.total * 4;
  }
  off = sizeof(Header);
  for (CheckpointSet& s : v.sets) {
    SetHeader sh;
    std::memcpy(&sh, buf.data() + off, sizeof sh);
    off += sizeof sh;
    const std::size_t bytes = s.params->total * 4;
    std::memcpy(s.params->w, buf.data() + off, bytes);
    std::memcpy(s.params->m, buf.data() + off + bytes, bytes);
    std::memcpy(s.params->v, buf.data() + off + 2 * bytes, bytes);
    off += 3 * bytes;
    if (s.adam != nullptr) *s.adam = sh.adam;
  }
  for (engine::Rng* r : v.rngs) {
    std::memcpy(r->s, buf.data() + off, sizeof r->s);
    off += sizeof r->s;
  }
  v.counters = h.counters;
}

}  // namespace nets
