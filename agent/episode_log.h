// The training run's episode log, runs/NAME/episodes.bin (docs/formats.md "Episode log"):
// every training and evaluation episode as seed + actions + final Data hash, so that `loadkit
// replay runs/NAME --episode K` re-executes one and a slim checkpoint rebuilds its experience
// memory.
//
//   agent::EpisodeLog log;                          // fixed buffers, no heap per step
//   agent::episode_log_create(log, "runs/x/episodes.bin", header);   // a fresh run
//   std::string note = agent::episode_log_resume(log, path, header, keep);  // a resumed one
//   agent::episode_log_begin(log, seed);            // right after reset(m, d, seed)
//   agent::episode_log_action(log, a);              // before each step(m, d, a)
//   agent::episode_log_end(log, kitchen::hash(d), kind, step);  // one fwrite + fflush
//
// Each episode is one record appended with a single write; its fixed part (index, kind,
// count, ...) and its whole bytes carry their own checksums. Records are training or
// evaluation episodes (EpisodeKind): an evaluation runs while a training episode is open, so
// each kind has its own open episode, and records are indexed 0, 1, 2, ... in the order they
// end, whatever their kind.
//
// Damage rules (the reader decides the same way for every caller):
//  - a torn tail (the file ends inside a record, as a kill mid-write leaves it) is ignored by
//    readers and cut by episode_log_resume, which says so in its one-line note;
//  - any other damage (a checksum mismatch, a wrong index, count or kind in a complete
//    record) refuses the file: FormatError naming the file, the record and the reason, and
//    nothing is truncated;
//  - resuming with fewer complete records than the checkpoint counts, or with no log at all,
//    is refused.
#pragma once

#include <cstdint>
#include <cstdio>
#include <functional>
#include <string>
#include <vector>

#include "kitchen/action.h"
#include "kitchen/replay.h"
#include "kitchen/trace.h"

namespace agent {

// 3: per-record header checksum, agent and preset in the log's own header (the trace header
// it embeds keeps a neutral producer). Older logs are refused.
inline constexpr std::uint32_t kEpisodeLogVersion = 3;
// Actions per logged episode: the paper's 500-step limit with 2x headroom; past it
// episode_log_action throws arena::CapacityError.
inline constexpr int kMaxEpisodeActions = 1000;
// Episode logs larger than this are refused before reading: a paper-length run (500K
// training steps, 5K evaluation frames every 25K) logs about 1.3 MB.
inline constexpr std::uint64_t kMaxEpisodeLogBytes = 256ull << 20;
// Agent and preset names in the log header (NUL-padded); longer names are refused.
inline constexpr int kEpisodeLogNameBytes = 32;

enum class EpisodeKind : std::uint8_t { Training = 0, Evaluation = 1 };
inline constexpr int kNumEpisodeKinds = 2;
const char* episode_kind_name(EpisodeKind k);

struct EpisodeLogHeader {
  kitchen::TraceHeader kitchen{};          // task, config, observation, seed, build
  char agent[kEpisodeLogNameBytes] = {};   // agent slug of the run
  char preset[kEpisodeLogNameBytes] = {};  // network preset of the run
};

// The episode being logged (one per kind). Plain data: the run checkpoint keeps the open
// training episode, so a resumed run logs it whole.
struct OpenEpisode {
  std::uint64_t seed = 0;
  int num_actions = 0;
  bool open = false;
  kitchen::Action actions[kMaxEpisodeActions];
};

// Bytes of a record's fixed part: u32 magic, u32 index, u32 kind, u32 count, u64 step,
// u64 seed, u64 final hash, u64 XXH64 of those 40 bytes.
inline constexpr std::size_t kEpisodeRecordFixedBytes = 48;

struct EpisodeLog {
  std::FILE* file = nullptr;
  EpisodeLogHeader header{};
  std::uint32_t next_index = 0;  // index of the next record
  OpenEpisode episode[kNumEpisodeKinds];
  std::uint8_t record[kEpisodeRecordFixedBytes + 2 * kMaxEpisodeActions + 8];  // one record
};

// Starts a log at PATH with its header (written atomically, replacing any older log).
void episode_log_create(EpisodeLog& log, const std::string& path, const EpisodeLogHeader& h);
// Reopens an existing log to append after its first `keep` records (those a resumed run's
// checkpoint counts); later records and a torn tail are cut. Refused (FormatError): no log,
// another task/config/agent/layout/version, damage before the tail, fewer than `keep`
// complete records. Returns a one-line note of what was cut ("" when nothing).
std::string episode_log_resume(EpisodeLog& log, const std::string& path, const EpisodeLogHeader& h,
                               std::uint32_t keep);
// Writes the header and first `keep` records of the log at FROM to TO, atomically (a slim copy
// of a run). Refused like episode_log_resume; FROM is not changed. Returns a one-line note of
// what the copy leaves out (later records, a torn tail), "" when nothing.
std::string episode_log_copy(const std::string& from, const std::string& to,
                             const EpisodeLogHeader& h, std::uint32_t keep);
void episode_log_begin(EpisodeLog& log, std::uint64_t seed,
                       EpisodeKind kind = EpisodeKind::Training);
void episode_log_action(EpisodeLog& log, kitchen::Action a,
                        EpisodeKind kind = EpisodeKind::Training);
// Appends the open episode of `kind` as the next record; `step`: the training env step at
// which it ended (training) or at which the evaluation ran (evaluation).
void episode_log_end(EpisodeLog& log, std::uint64_t final_data_hash,
                     EpisodeKind kind = EpisodeKind::Training, std::uint64_t step = 0);
void episode_log_close(EpisodeLog& log);

struct LoggedEpisode {
  std::uint32_t index = 0;
  EpisodeKind kind = EpisodeKind::Training;
  std::uint64_t step = 0;
  std::uint64_t seed = 0;
  std::uint64_t final_hash = 0;
  std::vector<kitchen::Action> actions;
};

// What a whole log holds (the parse of one file, torn tail noted, damage refused).
struct EpisodeLogContents {
  EpisodeLogHeader header{};
  std::vector<LoggedEpisode> episodes;  // the complete records, in index order
  std::uint64_t valid_bytes = 0;        // header + complete records
  std::uint64_t torn_bytes = 0;         // an incomplete last record (0 when none)
};
// Parses a log's bytes. False + one line (without the file name) on damage.
bool parse_episode_log(const std::uint8_t* bytes, std::size_t size, EpisodeLogContents* out,
                       std::string* err);
// Reads and parses PATH (regular files up to kMaxEpisodeLogBytes). False + one line.
bool read_episode_log(const std::string& path, EpisodeLogContents* out, std::string* err);
// Reads episode `index` (and the header). False + one line when missing or malformed.
bool read_logged_episode(const std::string& path, std::uint32_t index, EpisodeLogHeader* h,
                         LoggedEpisode* out, std::string* err);
// Reads the header and hands records 0 .. count-1 to f in order (a training run's replay is
// rebuilt from them). False + one line when the file is malformed or holds fewer than
// `count` complete records.
bool for_each_logged_episode(const std::string& path, std::uint32_t count, EpisodeLogHeader* h,
                             const std::function<void(const LoggedEpisode&)>& f, std::string* err);

// Re-executes a logged episode in its kitchen (kitchen::replay_actions).
kitchen::EpisodeReplay replay_logged_episode(const EpisodeLogHeader& h, const LoggedEpisode& e,
                                             const kitchen::ReplayOptions& opt);

}  // namespace agent
