// The episode log: its byte format, the strict reader and the appending writer.
//
// File: magic "LKEPLOG\0", u32 version 3, u32 kitchen config flags, the trace header
// (kitchen::put_trace_header), char agent[32], char preset[32], u64 XXH64 of those bytes;
// then records: u32 "EPE3", u32 index, u32 kind, u32 count, u64 step, u64 seed, u64 final
// hash, u64 XXH64 of those 40 bytes, u16 actions[count] (type | target << 8), u64 XXH64 of
// the record bytes before it.
#include "agent/episode_log.h"

#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <system_error>

#include "agent/serialize.h"
#include "arena/arena.h"
#include "engine/binary_io.h"
#include "engine/hash.h"
#include "kitchen/trace_file.h"

namespace agent {

namespace {

constexpr char kLogMagic[8] = {'L', 'K', 'E', 'P', 'L', 'O', 'G', '\0'};
constexpr std::uint32_t kRecordMagic = 0x33455045u;                     // "EPE3"
constexpr std::size_t kRecordHeadBytes = kEpisodeRecordFixedBytes - 8;  // before its checksum

bool bad(std::string* err, const std::string& why) {
  if (err != nullptr) *err = why;
  return false;
}

std::vector<std::uint8_t> header_bytes(const EpisodeLogHeader& h) {
  std::vector<std::uint8_t> out;
  engine::ByteWriter w{out};
  w.bytes(kLogMagic, sizeof kLogMagic);
  w.pod(kEpisodeLogVersion);
  w.pod(kitchen::trace_config_flags(h.kitchen.cfg));
  kitchen::put_trace_header(w, h.kitchen);
  w.bytes(h.agent, sizeof h.agent);
  w.bytes(h.preset, sizeof h.preset);
  w.pod(engine::hash_bytes(out.data(), out.size()));
  return out;
}

bool parse_header(engine::ByteReader& r, EpisodeLogHeader* h, std::string* err) {
  char magic[8];
  std::uint32_t version = 0, cfg_flags = 0;
  if (!r.bytes(magic, sizeof magic) || std::memcmp(magic, kLogMagic, 8) != 0)
    return bad(err, "not an episode log");
  if (!r.pod(&version) || !r.pod(&cfg_flags)) return bad(err, "truncated header");
  if (version != kEpisodeLogVersion)
    return bad(err, "episode log version " + std::to_string(version) + ", this build reads " +
                        std::to_string(kEpisodeLogVersion) + " only");
  if (!kitchen::apply_trace_config_flags(cfg_flags, &h->kitchen.cfg, err)) return false;
  if (!kitchen::get_trace_header(r, &h->kitchen, err)) return false;
  r.bytes(h->agent, sizeof h->agent);
  r.bytes(h->preset, sizeof h->preset);
  const std::size_t covered = r.at;
  std::uint64_t sum = 0;
  if (!r.pod(&sum)) return bad(err, "truncated header");
  if (engine::hash_bytes(r.p, covered) != sum) return bad(err, "header checksum mismatch");
  if (h->agent[kEpisodeLogNameBytes - 1] != '\0' || h->preset[kEpisodeLogNameBytes - 1] != '\0')
    return bad(err, "unterminated agent or preset name");
  return true;
}

// Everything but the build fingerprint must match for a run to append to a log.
bool same_run(const EpisodeLogHeader& a, const EpisodeLogHeader& b) {
  EpisodeLogHeader x = a, y = b;
  x.kitchen.fingerprint = y.kitchen.fingerprint = 0;
  return header_bytes(x) == header_bytes(y);
}

}  // namespace

const char* episode_kind_name(EpisodeKind k) {
  return k == EpisodeKind::Evaluation ? "evaluation" : "training";
}

bool parse_episode_log(const std::uint8_t* bytes, std::size_t size, EpisodeLogContents* out,
                       std::string* err) {
  engine::ByteReader r{bytes, size};
  EpisodeLogContents c;
  if (!parse_header(r, &c.header, err)) return false;
  for (std::uint32_t k = 0;; ++k) {
    c.valid_bytes = r.at;
    const std::size_t left = r.remaining();
    if (left == 0) break;
    const std::string which = "record " + std::to_string(k);
    // the file ends inside a record's fixed part: a torn tail
    if (left < kEpisodeRecordFixedBytes) {
      c.torn_bytes = left;
      break;
    }
    const std::uint8_t* rec = r.p + r.at;
    std::uint32_t magic, idx, kind, count;
    std::uint64_t step, seed, fh, head_sum;
    r.pod(&magic);
    r.pod(&idx);
    r.pod(&kind);
    r.pod(&count);
    r.pod(&step);
    r.pod(&seed);
    r.pod(&fh);
    r.pod(&head_sum);
    if (engine::hash_bytes(rec, kRecordHeadBytes) != head_sum)
      return bad(err, which + " (byte " + std::to_string(c.valid_bytes) +
                          "): header checksum mismatch (damaged)");
    if (magic != kRecordMagic) return bad(err, which + ": bad record magic");
    if (idx != k) return bad(err, which + " carries index " + std::to_string(idx));
    if (kind >= kNumEpisodeKinds) return bad(err, which + ": unknown kind " + std::to_string(kind));
    if (count > static_cast<std::uint32_t>(kMaxEpisodeActions))
      return bad(err, which + ": " + std::to_string(count) + " actions, over the cap " +
                          std::to_string(kMaxEpisodeActions));
    const std::size_t body = static_cast<std::size_t>(count) * 2;
    // a complete, valid fixed part whose actions or checksum the file ends inside: torn
    if (r.remaining() < body + 8) {
      c.torn_bytes = left;
      break;
    }
    LoggedEpisode e;
    e.index = idx;
    e.kind = static_cast<EpisodeKind>(kind);
    e.step = step;
    e.seed = seed;
    e.final_hash = fh;
    e.actions.resize(count);
    for (std::uint32_t i = 0; i < count; ++i) {
      std::uint8_t a[2];
      r.bytes(a, 2);
      if (a[0] >= kitchen::kNumActionTypes)
        return bad(err, which + ": action " + std::to_string(i) + " has an unknown type");
      e.actions[i] = kitchen::Action{a[0], a[1]};
    }
    std::uint64_t sum = 0;
    r.pod(&sum);
    if (engine::hash_bytes(rec, kEpisodeRecordFixedBytes + body) != sum)
      return bad(err, which + " (byte " + std::to_string(c.valid_bytes) +
                          "): checksum mismatch (damaged)");
    c.episodes.push_back(std::move(e));
  }
  *out = std::move(c);
  return true;
}

bool read_episode_log(const std::string& path, EpisodeLogContents* out, std::string* err) {
  std::vector<std::uint8_t> bytes;
  if (!engine::read_file_capped(path, kMaxEpisodeLogBytes, &bytes, err)) return false;
  std::string why;
  if (!parse_episode_log(bytes.data(), bytes.size(), out, &why)) return bad(err, path + ": " + why);
  return true;
}

void episode_log_create(EpisodeLog& log, const std::string& path, const EpisodeLogHeader& h) {
  episode_log_close(log);
  try {
    engine::write_file_atomic(path, header_bytes(h));
  } catch (const engine::IoError& e) {
    throw FormatError(e.what());
  }
  log.file = std::fopen(path.c_str(), "ab");
  if (log.file == nullptr) throw FormatError("cannot append to " + path);
  log.header = h;
  log.next_index = 0;
}

namespace {
// Reads a log a run continues from: refuses (FormatError) a missing, damaged or foreign log
// and one with fewer than `keep` complete records. Returns the parse and the file bytes
// that end after record keep-1.
std::uint64_t checked_prefix(const std::string& path, const EpisodeLogHeader& h, std::uint32_t keep,
                             EpisodeLogContents* c) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec))
    throw FormatError(path +
                      ": missing: a resumed run needs the episode log its checkpoint counts " +
                      std::to_string(keep) + " records of");
  std::string err;
  if (!read_episode_log(path, c, &err)) throw FormatError(err + "; nothing was truncated");
  if (!same_run(c->header, h))
    throw FormatError(path + ": existing log was written for another task/config/agent");
  if (c->episodes.size() < keep)
    throw FormatError(path + ": holds " + std::to_string(c->episodes.size()) +
                      " complete records, the checkpoint counts " + std::to_string(keep) +
                      "; nothing was truncated");
  std::uint64_t end = header_bytes(h).size();
  for (std::uint32_t k = 0; k < keep; ++k)
    end += kEpisodeRecordFixedBytes + 2 * c->episodes[k].actions.size() + 8;
  return end;
}

// One line saying what a resume cuts or a copy leaves out past the first `keep` records.
std::string cut_note(const std::string& path, const EpisodeLogContents& c, std::uint32_t keep,
                     const char* records_verb, const char* torn_verb) {
  std::string note;
  if (keep < c.episodes.size())
    note = path + ": " + records_verb + " " + std::to_string(c.episodes.size() - keep) +
           " record(s) written after the checkpoint";
  if (c.torn_bytes > 0)
    note += std::string(note.empty() ? path + ": " : "; ") + torn_verb + " a torn last record (" +
            std::to_string(c.torn_bytes) + " bytes at byte " + std::to_string(c.valid_bytes) + ")";
  return note;
}
}  // namespace

std::string episode_log_resume(EpisodeLog& log, const std::string& path, const EpisodeLogHeader& h,
                               std::uint32_t keep) {
  episode_log_close(log);
  EpisodeLogContents c;
  const std::uint64_t end = checked_prefix(path, h, keep, &c);
  const std::string note = cut_note(path, c, keep, "dropped", "cut");
  std::uint64_t size = 0;
  std::string err;
  if (!engine::regular_file_size(path, &size, &err)) throw FormatError(err);
  std::error_code ec;
  if (size != end) std::filesystem::resize_file(path, end, ec);
  if (ec) throw FormatError(path + ": cannot truncate: " + ec.message());
  log.file = std::fopen(path.c_str(), "ab");
  if (log.file == nullptr) throw FormatError("cannot append to " + path);
  log.header = h;
  log.next_index = keep;
  for (OpenEpisode& e : log.episode) e.open = false;
  return note;
}

std::string episode_log_copy(const std::string& from, const std::string& to,
                             const EpisodeLogHeader& h, std::uint32_t keep) {
  EpisodeLogContents c;
  const std::uint64_t end = checked_prefix(from, h, keep, &c);
  std::vector<std::uint8_t> bytes;
  std::string err;
  if (!engine::read_file_capped(from, kMaxEpisodeLogBytes, &bytes, &err)) throw FormatError(err);
  if (bytes.size() < end) throw FormatError(from + ": changed while it was read");
  try {
    engine::write_file_atomic(to, bytes.data(), static_cast<std::size_t>(end));
  } catch (const engine::IoError& e) {
    throw FormatError(e.what());
  }
  return cut_note(from, c, keep, "left out", "left out");
}

void episode_log_begin(EpisodeLog& log, std::uint64_t seed, EpisodeKind kind) {
  OpenEpisode& e = log.episode[static_cast<int>(kind)];
  e.seed = seed;
  e.num_actions = 0;
  e.open = true;
}

void episode_log_action(EpisodeLog& log, kitchen::Action a, EpisodeKind kind) {
  OpenEpisode& e = log.episode[static_cast<int>(kind)];
  if (!e.open) return;
  if (e.num_actions >= kMaxEpisodeActions)
    arena::throw_capacity("episode log actions", kMaxEpisodeActions);
  e.actions[e.num_actions++] = a;
}

void episode_log_end(EpisodeLog& log, std::uint64_t final_data_hash, EpisodeKind kind,
                     std::uint64_t step) {
  OpenEpisode& e = log.episode[static_cast<int>(kind)];
  if (log.file == nullptr || !e.open) return;
  std::uint8_t* p = log.record;
  auto put = [&p](const void* v, std::size_t n) {
    std::memcpy(p, v, n);
    p += n;
  };
  const auto count = static_cast<std::uint32_t>(e.num_actions);
  const auto kind_u32 = static_cast<std::uint32_t>(kind);
  put(&kRecordMagic, 4);
  put(&log.next_index, 4);
  put(&kind_u32, 4);
  put(&count, 4);
  put(&step, 8);
  put(&e.seed, 8);
  put(&final_data_hash, 8);
  const std::uint64_t head_sum = engine::hash_bytes(log.record, kRecordHeadBytes);
  put(&head_sum, 8);
  for (int k = 0; k < e.num_actions; ++k) {
    const std::uint16_t v =
        static_cast<std::uint16_t>(e.actions[k].type | (e.actions[k].target << 8));
    put(&v, 2);
  }
  const std::uint64_t sum =
      engine::hash_bytes(log.record, static_cast<std::size_t>(p - log.record));
  put(&sum, 8);
  const auto n = static_cast<std::size_t>(p - log.record);
  if (std::fwrite(log.record, 1, n, log.file) != n || std::fflush(log.file) != 0)
    throw FormatError("episode log: write failed");
  ++log.next_index;
  e.open = false;
}

void episode_log_close(EpisodeLog& log) {
  if (log.file != nullptr) std::fclose(log.file);
  log.file = nullptr;
  for (OpenEpisode& e : log.episode) e.open = false;
}

bool read_logged_episode(const std::string& path, std::uint32_t index, EpisodeLogHeader* h,
                         LoggedEpisode* out, std::string* err) {
  EpisodeLogContents c;
  if (!read_episode_log(path, &c, err)) return false;
  *h = c.header;
  if (index >= c.episodes.size())
    return bad(err, "no episode " + std::to_string(index) + " in " + path + " (" +
                        std::to_string(c.episodes.size()) + " complete episodes)");
  *out = std::move(c.episodes[index]);
  return true;
}

bool for_each_logged_episode(const std::string& path, std::uint32_t count, EpisodeLogHeader* h,
                             const std::function<void(const LoggedEpisode&)>& f, std::string* err) {
  EpisodeLogContents c;
  if (!read_episode_log(path, &c, err)) return false;
  *h = c.header;
  if (c.episodes.size() < count)
    return bad(err, path + ": " + std::to_string(c.episodes.size()) + " complete episodes, " +
                        std::to_string(count) + " expected");
  for (std::uint32_t k = 0; k < count; ++k) f(c.episodes[k]);
  return true;
}

kitchen::EpisodeReplay replay_logged_episode(const EpisodeLogHeader& h, const LoggedEpisode& e,
                                             const kitchen::ReplayOptions& opt) {
  return kitchen::replay_actions(h.kitchen, e.seed, e.actions.data(), e.actions.size(),
                                 e.final_hash, opt);
}

}  // namespace agent
