// Slim checkpoints and the experience memory rebuild from the episode log (see slim_checkpoint.h).
#include "agent/slim_checkpoint.h"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <vector>

#include "agent/metrics.h"
#include "agent/run.h"
#include "agent/run_text.h"
#include "agent/serialize.h"
#include "kitchen/model.h"
#include "kitchen/trace.h"

namespace agent {

namespace {

// Hands the run's logged training episodes (records before logged_episodes) to f, in
// order; throws FormatError (one line) when the log cannot be read or is short.
template <class F>
void for_each_training_episode(const Run& run, const std::string& log_path, F&& f) {
  EpisodeLogHeader h;
  std::string err;
  if (!for_each_logged_episode(
          log_path, static_cast<std::uint32_t>(run.st.logged_episodes), &h,
          [&](const LoggedEpisode& e) {
            if (e.kind == EpisodeKind::Training) f(e);
          },
          &err))
    throw FormatError(err);
}

}  // namespace

// Re-simulates the run's training episodes from its log (records before
// logged_episodes; evaluation records never touch the memory), then the open episode,
// pushing each buffer's frames from its summary's oldest frame on, as loop() pushed them:
// memory_step per action into the main buffer, and a successful episode into the SIL
// buffer (played a second time here rather than copied, because the main buffer may not
// hold all of it). Each episode must end at its last action in its recorded state, so a
// log that is not this run's stops at the first episode that differs; the caller compares
// the buffers with the summaries. Leaves run.env at the open episode's last step.
// Returns the seconds it took.
double rebuild_memories(Run& run, const std::string& log_path, const OpenEpisode& open,
                        const MemorySummary& main_sum, const MemorySummary& sil_sum) {
  const double t0 = now_seconds();
  auto start_at = [](ExperienceMemory& r, const MemorySummary& sum) {
    memory_clear(r);
    if (sum.record == kNoFrames) return;
    r.head = r.tail = sum.tail;
    r.obj_head = sum.obj_begin;
  };
  start_at(run.main, main_sum);
  start_at(run.sil, sil_sum);
  auto fail = [&](const std::string& why) {
    throw FormatError(log_path + ": " + why +
                      "; the log does not rebuild this run's experience memory");
  };
  constexpr std::uint64_t kNone = ~0ull;
  // the first frame of the episode in `record` that a buffer holds
  auto first_held = [](const MemorySummary& sum, std::uint64_t record) {
    if (sum.record == kNoFrames || record < sum.record) return kNone;
    return record == sum.record ? sum.frame : 0;
  };
  // one episode from its reset, frames from `from` on pushed into `into`; false when an
  // action ends it before its last one
  std::uint64_t open_start = kNone;
  auto play = [&](std::uint64_t seed, const kitchen::Action* actions, std::size_t n,
                  ExperienceMemory& into, std::uint64_t from, kitchen::StepResult* last) {
    env_reset(run.env, seed);
    if (from == 0) open_start = memory_begin(into, env_frame(run.env));
    for (std::size_t i = 0; i < n; ++i) {
      if (i > 0 && last->done) return false;
      const kitchen::Action a = actions[i];
      if (a.type >= kitchen::kNumActionTypes) return false;
      *last = env_step(run.env, a);
      if (i + 1 == from) memory_begin(into, env_frame(run.env));
      if (from != kNone && i + 1 > from)
        memory_step(into, a.type, a.target, last->reward, last->success, env_frame(run.env));
    }
    return true;
  };
  const std::uint64_t first = std::min(main_sum.record, sil_sum.record);
  std::uint64_t last_step = 0;  // the training step at which the last logged episode ended
  for_each_training_episode(run, log_path, [&](const LoggedEpisode& e) {
    last_step = e.step;
    if (e.index < first) return;
    const std::string which = "training record " + std::to_string(e.index);
    kitchen::StepResult last{};
    if (!play(e.seed, e.actions.data(), e.actions.size(), run.main, first_held(main_sum, e.index),
              &last) ||
        !last.done)
      fail(which + " does not end at its last action");
    if (kitchen::hash(*run.env.data) != e.final_hash)
      fail(which + " ends in another state than recorded");
    const std::uint64_t sil_from = first_held(sil_sum, e.index);
    if (last.success && sil_from != kNone)
      play(e.seed, e.actions.data(), e.actions.size(), run.sil, sil_from, &last);
  });
  kitchen::StepResult last{};
  open_start = kNone;
  const std::uint64_t open_from = first_held(main_sum, kOpenRecord);
  if (!open.open ||
      !play(open.seed, open.actions, static_cast<std::size_t>(open.num_actions), run.main,
            open_from, &last) ||
      (open.num_actions > 0 && last.done))
    fail("the checkpoint's open episode does not replay");
  if (last_step + static_cast<std::uint64_t>(open.num_actions) != run.st.step ||
      (open_from == 0 && open_start != run.st.episode_start))
    fail("its last training episode ends at step " + std::to_string(last_step) +
         ", which with the open episode's " + std::to_string(open.num_actions) +
         " steps is not the checkpoint's step " + std::to_string(run.st.step));
  run.main.evicted_early = main_sum.evicted_early;
  run.sil.evicted_early = sil_sum.evicted_early;
  return now_seconds() - t0;
}

bool matches(const ExperienceMemory& r, const MemorySummary& sum) {
  return memory_hash(r) == sum.hash && r.evicted_early == sum.evicted_early;
}

namespace {

// The summaries of the buffers as loaded from a full checkpoint: where each one's oldest
// live frame comes from, found by walking the log's training episodes back from the open
// one (main buffer: every episode, 1 + actions frames each; SIL buffer: the successful
// ones, which a forward simulation of the log finds). Throws when the log begins after a
// buffer's oldest frame.
void summarize_for_rebuild(Run& run, const std::string& log_path, MemorySummary sums[2]) {
  struct Episode {
    std::uint64_t index, frames;
    bool success;
  };
  std::vector<Episode> episodes;
  const auto saved = std::make_unique<kitchen::Data>(*run.env.data);
  for_each_training_episode(run, log_path, [&](const LoggedEpisode& e) {
    env_reset(run.env, e.seed);
    kitchen::StepResult last{};
    for (const kitchen::Action& a : e.actions) last = env_step(run.env, a);
    episodes.push_back({e.index, 1 + e.actions.size(), last.success});
  });
  *run.env.data = *saved;
  const ExperienceMemory* buffers[2] = {&run.main, &run.sil};
  for (int b = 0; b < 2; ++b) {
    const ExperienceMemory& r = *buffers[b];
    MemorySummary& sum = sums[b];
    sum.hash = memory_hash(r);
    sum.evicted_early = r.evicted_early;
    sum.tail = r.tail;
    sum.obj_begin = r.head > r.tail ? r.obj_start[slot(r, r.tail)] : r.obj_head;
    sum.record = kNoFrames;
    if (r.head == r.tail) continue;
    std::uint64_t start = r.head;  // seq of the first frame of the episode walked back to
    if (b == 0) {
      start = run.st.episode_start;
      if (r.tail >= start) {
        sum.record = kOpenRecord;
        sum.frame = r.tail - start;
        continue;
      }
    }
    for (auto e = episodes.rbegin(); e != episodes.rend() && sum.record == kNoFrames; ++e) {
      if (b == 1 && !e->success) continue;
      start -= e->frames;
      if (r.tail >= start) {
        sum.record = e->index;
        sum.frame = r.tail - start;
      }
    }
    if (sum.record == kNoFrames)
      throw FormatError(log_path + ": the log begins after the oldest frame of the " +
                        (b == 0 ? "replay" : "SIL") + " buffer, so it cannot rebuild it");
  }
}

}  // namespace

SlimResult slim_checkpoint(const std::string& run_dir, const std::string& out_dir) {
  namespace fs = std::filesystem;
  const std::string path = join(run_dir, "checkpoint.bin");
  SlimResult res;
  std::error_code size_ec;  // before reading: a running run may replace the file meanwhile
  res.full_bytes = std::filesystem::file_size(path, size_ec);
  Run run;
  LoadedRun loaded;
  load_run(run, run_dir, /*progress=*/false, loaded);
  const std::string log = join(run_dir, "episodes.bin");
  if (loaded.storage == MemoryStorage::Stored) {
    // prove the log rebuilds what the checkpoint holds before leaving the contents out
    summarize_for_rebuild(run, log, loaded.sums);
    const auto saved = std::make_unique<kitchen::Data>(*run.env.data);
    res.rebuild_seconds = rebuild_memories(run, log, loaded.open, loaded.sums[0], loaded.sums[1]);
    if (!matches(run.main, loaded.sums[0]) || !matches(run.sil, loaded.sums[1]) ||
        kitchen::hash(*run.env.data) != kitchen::hash(*saved))
      throw FormatError(log + ": the rebuilt experience memory differs from the one in " + path +
                        "; the log does not rebuild this run's experience memory");
  } else {
    res.rebuild_seconds = loaded.rebuild_seconds;
  }
  make_dir(out_dir);
  std::error_code ec;
  const bool in_place = fs::equivalent(run_dir, out_dir, ec);
  if (!in_place) {
    // a resumable run directory: the options, the rows and log records up to the checkpoint
    // config.txt and metrics.csv are checked whole before they are copied (run_text.h)
    const std::string cfg = join(run_dir, "config.txt");
    const std::string cfg_text = read_text_file(cfg, kMaxConfigTextBytes);
    parse_config_text(cfg, cfg_text);
    write_file_atomic(join(out_dir, "config.txt"), cfg_text);
    copy_metrics(join(run_dir, "metrics.csv"), join(out_dir, "metrics.csv"), run.st.step);
    // the records the checkpoint counts (a torn tail and later records are left out)
    res.log_note = episode_log_copy(log, join(out_dir, "episodes.bin"), episode_log_header(run),
                                    static_cast<std::uint32_t>(run.st.logged_episodes));
  }
  write_checkpoint(run, loaded.open, MemoryStorage::Rebuilt, join(out_dir, "checkpoint.bin"),
                   loaded.sums);
  res.step = run.st.step;
  res.episodes = run.st.logged_episodes;
  res.slim_bytes = fs::file_size(join(out_dir, "checkpoint.bin"), ec);
  return res;
}

}  // namespace agent
