// Writing and reading run checkpoints (see run_checkpoint.h).
#include "agent/run_checkpoint.h"

#include <cstdio>
#include <cstring>
#include <memory>
#include <stdexcept>
#include <type_traits>

#include "agent/learner_checkpoint.h"
#include "agent/protocol.h"
#include "agent/run.h"
#include "agent/serialize.h"
#include "agent/slim_checkpoint.h"
#include "engine/fingerprint.h"
#include "engine/hash.h"
#include "kitchen/data_check.h"
#include "kitchen/model.h"

namespace agent {

namespace {

constexpr char kMagic[8] = {'L', 'K', 'R', 'U', 'N', 'C', 'K', 'P'};
constexpr std::size_t kMaxName = 64;  // task, agent, preset and protocol names (longest: 16)

static_assert(std::is_trivially_copyable_v<kitchen::Data>, "kitchen::Data is saved as bytes");

// One header field, by type: names as strings, flags as one byte, the rest as bytes.
void put_field(Writer& w, const std::string& v) {
  w.str(v);
}
void put_field(Writer& w, bool v) {
  w.pod(static_cast<std::uint8_t>(v ? 1 : 0));
}
template <class T>
void put_field(Writer& w, const T& v) {
  w.pod(v);
}
void get_field(Reader& r, std::string* v, const char* name) {
  *v = r.str(kMaxName);
  // a name is echoed in one-line refusals (an unknown task, say): printable, no spaces
  for (const char ch : *v)
    if (ch <= ' ' || ch > '~')
      throw FormatError(r.path() + ": malformed configuration (" + name + ")");
}
void get_field(Reader& r, bool* v, const char* name) {
  std::uint8_t b = 0;
  r.pod(&b);
  if (b > 1) throw FormatError(r.path() + ": malformed configuration (" + name + ")");
  *v = b != 0;
}
template <class T>
void get_field(Reader& r, T* v, const char*) {
  r.pod(v);
}

void save_state(const TrainState& s, Writer& w) {
#define LK_X(name, T, since) w.pod(s.name);
  LK_TRAIN_STATE(LK_X)
#undef LK_X
}
void load_state(TrainState& s, Reader& r, std::uint32_t version) {
#define LK_X(name, T, since) \
  if (version >= since) r.pod(&s.name);
  LK_TRAIN_STATE(LK_X)
#undef LK_X
}

// The open training episode of the log, field by field (OpenEpisode has padding).
void save_open_episode(const OpenEpisode& e, Writer& w) {
  w.pod(e.seed);
  w.pod(static_cast<std::int32_t>(e.num_actions));
  w.pod(static_cast<std::uint8_t>(e.open ? 1 : 0));
  w.bytes(e.actions, sizeof(kitchen::Action) * static_cast<std::size_t>(e.num_actions));
}
void load_open_episode(OpenEpisode& e, Reader& r) {
  std::int32_t n = 0;
  std::uint8_t is_open = 0;
  r.pod(&e.seed);
  r.pod(&n);
  r.pod(&is_open);
  if (n < 0 || n > kMaxEpisodeActions || is_open > 1)
    throw FormatError(r.path() + ": malformed open episode");
  e.num_actions = n;
  e.open = is_open != 0;
  r.bytes(e.actions, sizeof(kitchen::Action) * static_cast<std::size_t>(n));
}

}  // namespace

void write_run_header(const TrainConfig& c, Writer& w) {
  w.bytes(kMagic, sizeof kMagic);
  w.pod(kRunVersion);
  w.pod(engine::build_fingerprint().hash);
#define LK_X(name, since) put_field(w, c.name);
  LK_TRAIN_CONFIG(LK_X)
#undef LK_X
  w.section_end();
}

TrainConfig read_run_header(Reader& r, std::uint32_t* version_out) {
  char magic[8];
  r.bytes(magic, sizeof magic);
  if (std::memcmp(magic, kMagic, sizeof magic) != 0)
    throw FormatError(r.path() + ": not a loadkit run checkpoint");
  std::uint32_t version = 0;
  r.pod(&version);
  if (version < kOldestRunVersion || version > kRunVersion)
    throw FormatError(r.path() + ": checkpoint version " + std::to_string(version) +
                      ", this binary reads " + std::to_string(kOldestRunVersion) + " to " +
                      std::to_string(kRunVersion));
  std::uint64_t fp = 0;
  r.pod(&fp);
  if (fp != engine::build_fingerprint().hash)
    throw FormatError(r.path() + ": written by another build (fingerprint " + engine::hex64(fp) +
                      ", this binary " + engine::hex64(engine::build_fingerprint().hash) + ")");
  TrainConfig c;
#define LK_X(name, since) \
  if (version >= since) get_field(r, &c.name, #name);
  LK_TRAIN_CONFIG(LK_X)
#undef LK_X
  r.section_end();
  // fields written after this checkpoint's version: the values its run had
  if (version < 9) c.protocol = protocol_of(c);
  if (version < 10) c.visibility = "rendered";
  if (version < 11) c.layout = kitchen::kFirstLayout;
  if (version_out != nullptr) *version_out = version;
  try {
    validate(c);
  } catch (const std::invalid_argument& e) {
    throw FormatError(r.path() + ": malformed configuration (" + e.what() + ")");
  }
  // the buffers and the budget are sized from these: refuse forged values before that
  const auto over = [&](const char* field, std::uint64_t v, std::uint64_t cap) {
    if (v > cap)
      throw FormatError(r.path() + ": malformed configuration (" + field + " " + std::to_string(v) +
                        " over its cap " + std::to_string(cap) + ")");
  };
  over("replay_frames", c.replay_frames, kMaxCheckpointReplayFrames);
  over("sil_frames", c.sil_frames, kMaxCheckpointSilFrames);
  over("steps", c.steps, kMaxCheckpointSteps);
  over("eval_every", c.eval_every, kMaxCheckpointSteps);
  over("eval_frames", c.eval_frames, kMaxCheckpointSteps);
  over("learn_start", c.learn_start, kMaxCheckpointSteps);
  return c;
}

namespace {

// The loop state's counts against each other and the run's budget: what a checksum cannot
// prove (it proves the bytes were written, not that they are a state).
void check_state(const TrainState& st, const TrainConfig& c, std::uint32_t version,
                 const std::string& path) {
  if (st.step > c.steps)
    throw FormatError(path + ": malformed state (step " + std::to_string(st.step) +
                      " beyond the run's budget of " + std::to_string(c.steps) + ")");
  if (st.logged_episodes > 0xFFFFFFFFull)
    throw FormatError(path + ": malformed state (episode log record count)");
  // since version 12 the first success's step is recorded with the success count
  if (version >= 12 &&
      (st.first_success_step > st.step || (st.first_success_step == 0) != (st.successes == 0)))
    throw FormatError(path + ": malformed state (first success at step " +
                      std::to_string(st.first_success_step) + " with " +
                      std::to_string(st.successes) + " successes in " + std::to_string(st.step) +
                      " steps)");
}

// The sections after the learner (state, then the replay and SIL experience memories when
// stored), read as load_run reads them but kept nowhere: every checksum is verified, the
// state is checked as load_run checks it, and no byte may follow the last section, so a
// policy reader refuses the damage that resume would refuse. Returns the loop state's
// first_success_step.
std::uint64_t verify_after_learner(Reader& r, const TrainConfig& c, std::uint32_t version) {
  TrainState st;
  load_state(st, r, version);
  auto saved = std::make_unique<kitchen::Data>();
  r.bytes(saved.get(), sizeof(kitchen::Data));
  auto open = std::make_unique<OpenEpisode>();
  load_open_episode(*open, r);
  MemoryStorage storage = MemoryStorage::Stored;
  if (version >= 8) {
    std::uint8_t raw = 0;
    r.pod(&raw);
    if (raw != static_cast<std::uint8_t>(MemoryStorage::Stored) &&
        raw != static_cast<std::uint8_t>(MemoryStorage::Rebuilt))
      throw FormatError(r.path() + ": malformed experience memory storage");
    storage = static_cast<MemoryStorage>(raw);
    if (storage == MemoryStorage::Rebuilt) {
      MemorySummary sums[2];
      r.pod(&sums[0]);
      r.pod(&sums[1]);
    }
  }
  r.section_end();
  check_state(st, c, version, r.path());  // after the checksum: damage reads as damage
  if (storage == MemoryStorage::Stored) {
    memory_skip(r);
    r.section_end();
    memory_skip(r);
    r.section_end();
  }
  r.expect_end();  // bytes after the last section: not this format, or appended to
  return st.first_success_step;
}

}  // namespace

CheckpointLearner read_checkpoint_learner(const std::string& checkpoint) {
  Reader r(checkpoint);
  CheckpointLearner p;
  std::uint32_t version = 0;
  p.cfg = read_run_header(r, &version);  // validated: task, agent and preset parse
  p.learner = make_learner(p.cfg);
  learner_load(*p.learner, r);
  r.section_end();
  p.first_success_step = verify_after_learner(r, p.cfg, version);
  return p;
}

void write_checkpoint(const Run& run, const OpenEpisode& open, MemoryStorage storage,
                      const std::string& path, const MemorySummary* sums) {
  Writer w;
  w.open(path);
  write_run_header(run.cfg, w);
  learner_save(*run.learner, w);
  w.section_end();
  save_state(run.st, w);
  w.bytes(run.env.data.get(), sizeof(kitchen::Data));
  save_open_episode(open, w);
  w.pod(storage);
  if (storage == MemoryStorage::Rebuilt) {
    w.pod(sums[0]);
    w.pod(sums[1]);
  }
  w.section_end();
  if (storage == MemoryStorage::Stored) {
    memory_save(run.main, w);
    w.section_end();
    memory_save(run.sil, w);
    w.section_end();
  }
  w.commit();
}

void checkpoint_at_current_step(Run& run) {
  if (run.cfg.out.empty()) return;
  if (run.episodes) run.st.logged_episodes = run.episodes->next_index;
  write_checkpoint(run, run.episodes->episode[static_cast<int>(EpisodeKind::Training)],
                   MemoryStorage::Stored, join(run.cfg.out, "checkpoint.bin"));
}

void load_run(Run& run, const std::string& run_dir, bool progress, LoadedRun& out) {
  Reader r(join(run_dir, "checkpoint.bin"));
  std::uint32_t version = 0;
  TrainConfig c = read_run_header(r, &version);
  c.out = run_dir;
  c.progress = progress;
  build_run(run, c);
  learner_load(*run.learner, r);
  r.section_end();
  load_state(run.st, r, version);
  check_state(run.st, c, version, r.path());
  auto saved = std::make_unique<kitchen::Data>();
  r.bytes(saved.get(), sizeof(kitchen::Data));
  std::string why;  // the checksum proves the bytes were written, not that the state is one
  if (!kitchen::check_data(*run.env.model, *saved, &why))
    throw FormatError(r.path() + ": malformed kitchen state (" + why + ")");
  load_open_episode(out.open, r);
  if (version >= 8) {
    r.pod(&out.storage);
    if (out.storage != MemoryStorage::Stored && out.storage != MemoryStorage::Rebuilt)
      throw FormatError(r.path() + ": malformed experience memory storage");
    if (out.storage == MemoryStorage::Rebuilt) {
      r.pod(&out.sums[0]);
      r.pod(&out.sums[1]);
    }
  }
  r.section_end();
  if (out.storage == MemoryStorage::Stored) {
    memory_load(run.main, r);
    r.section_end();
    memory_load(run.sil, r);
    r.section_end();
  }
  r.expect_end();  // bytes after the last section: not this format, or appended to
  // every step pushes one frame and every episode one more for its reset, so a stored
  // replay buffer that does not fit the step count belongs to another state (a forged step)
  if (out.storage == MemoryStorage::Stored &&
      (run.main.head < run.st.step + 1 || run.main.head > 2 * run.st.step + 1))
    throw FormatError(r.path() + ": malformed state (step " + std::to_string(run.st.step) +
                      " does not fit the replay buffer's " + std::to_string(run.main.head) +
                      " frames pushed)");
  if (out.storage == MemoryStorage::Rebuilt) {
    for (const MemorySummary& sum : out.sums)
      if ((sum.record != kNoFrames && sum.record != kOpenRecord &&
           sum.record >= run.st.logged_episodes) ||
          sum.frame > static_cast<std::uint64_t>(kMaxEpisodeActions))
        throw FormatError(r.path() + ": malformed experience memory summary");
    if (progress)
      std::fprintf(stderr,
                   "resume: rebuilding the replay and SIL buffers from %llu logged episodes\n",
                   static_cast<unsigned long long>(run.st.logged_episodes));
    const std::string log = join(run_dir, "episodes.bin");
    out.rebuild_seconds = rebuild_memories(run, log, out.open, out.sums[0], out.sums[1]);
    if (!matches(run.main, out.sums[0]) || !matches(run.sil, out.sums[1]))
      throw FormatError(log +
                        ": the rebuilt experience memory differs from the checkpoint's summary");
    if (kitchen::hash(*run.env.data) != kitchen::hash(*saved))
      throw FormatError(log + ": the rebuilt kitchen state differs from the checkpoint's");
  }
  *run.env.data = *saved;
}

}  // namespace agent
