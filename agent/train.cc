#include "agent/train.h"

#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <type_traits>
#include <vector>

#include "agent/agents.h"
#include "agent/env.h"
#include "agent/learner.h"
#include "agent/policy.h"
#include "agent/replay.h"
#include "agent/serialize.h"
#include "arena/alloc_counter.h"
#include "engine/fingerprint.h"
#include "engine/hash.h"
#include "kitchen/model.h"
#include "kitchen/trace.h"

namespace agent {

namespace {

constexpr char kMagic[8] = {'L', 'K', 'R', 'U', 'N', 'C', 'K', 'P'};
// 2: the learner section records whether a COBRA head follows (version 1 had no such byte)
// 3: the episode log's record count and open training episode follow the kitchen Data
// 4: lr and target_tau in the header; 5: q_init; 6: model_temperature
// 7: sil_return_bound (a version-6 checkpoint reads as false, the only setting it had)
// 8: the replay is stored, or left out and rebuilt from episodes.bin (a slim checkpoint)
constexpr std::uint32_t kRunVersion = 8;
constexpr std::uint32_t kOldestReadVersion = 6;

// Everything of the loop that is not in the learner, the env or the replay: one list for
// save, load and hash.
// clang-format off
#define LK_TRAIN_STATE(X)                                                          \
  X(step, std::uint64_t)            /* env steps taken */                          \
  X(episodes, std::uint64_t)        /* training episodes finished */               \
  X(successes, std::uint64_t)       /* ... of which successful */                  \
  X(episode_seeds, std::uint64_t)   /* splitmix state: one seed per episode */     \
  X(explore, engine::Rng)           /* epsilon-greedy draws */                     \
  X(episode_start, std::uint64_t)   /* replay seq of the episode's first frame */  \
  X(episode_return, double)                                                        \
  X(loss_sum, double)               /* since the last metrics row */               \
  X(aux_sum, double)                                                               \
  X(loss_n, std::uint64_t)                                                         \
  X(evals, std::uint64_t)           /* metrics rows written */                     \
  X(max_eval_success, double)                                                      \
  X(last_eval_success, double)                                                     \
  X(seconds, double)                /* wall time spent training (not evaluating) */    \
  X(logged_episodes, std::uint64_t) /* records in OUT/episodes.bin at the checkpoint */
// clang-format on

struct TrainState {
#define LK_X(name, T) T name{};
  LK_TRAIN_STATE(LK_X)
#undef LK_X
};

void save_state(const TrainState& s, Writer& w) {
#define LK_X(name, T) w.pod(s.name);
  LK_TRAIN_STATE(LK_X)
#undef LK_X
}
void load_state(TrainState& s, Reader& r) {
#define LK_X(name, T) r.pod(&s.name);
  LK_TRAIN_STATE(LK_X)
#undef LK_X
}

static_assert(std::is_trivially_copyable_v<kitchen::Data>, "kitchen::Data is saved as bytes");

// How a checkpoint holds the replay and SIL buffers: their contents (~3 GB at 150,000
// frames), or only a summary of them, which resuming checks after re-simulating the run's
// training episodes from episodes.bin through the loop's pushes (a slim checkpoint).
enum class ReplayStorage : std::uint8_t { Stored = 0, Rebuilt = 1 };

// A slim checkpoint's account of one buffer: where its oldest live frame comes from, so a
// rebuild starts there (frame `frame` of the episode in log record `record`, pushed at
// seq `tail` with its objects from record index `obj_begin`), and what the rebuilt buffer
// must match (the hash of its counters and live contents, and the counter the hash leaves
// out). Starting at the oldest live frame, not at step 0, lets a log that begins later
// than the run (a run resumed without its log) rebuild as long as it covers the buffers.
struct ReplaySummary {
  std::uint64_t hash = 0;
  std::uint64_t evicted_early = 0;
  std::uint64_t tail = 0, obj_begin = 0;
  std::uint64_t record = 0;  // a log record index, kOpenRecord or kNoFrames
  std::uint64_t frame = 0;   // 0: the frame after the episode's reset; k: after action k
};
static_assert(sizeof(ReplaySummary) == 48, "ReplaySummary is saved as bytes");
inline constexpr std::uint64_t kOpenRecord = ~0ull - 1;  // the open training episode
inline constexpr std::uint64_t kNoFrames = ~0ull;        // an empty buffer

struct Run {
  TrainConfig cfg;
  AgentSpec spec{};
  kitchen::TaskId task{};
  Env env, eval_env;
  std::unique_ptr<Learner> learner;
  Replay main, sil;
  TrainState st;
  // training-episode log OUT/episodes.bin (kitchen/trace.h; set only when cfg.out is)
  std::unique_ptr<kitchen::EpisodeLog> episodes;
};

// The signal that asked the loop to stop (install_stop_signals), 0 while none has.
volatile std::sig_atomic_t g_stop_signal = 0;
extern "C" void request_stop(int sig) {
  g_stop_signal = sig;
}

double now_seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

std::uint64_t next_seed(std::uint64_t& state) {
  return engine::splitmix64(state);
}

void build_run(Run& run, const TrainConfig& config) {
  TrainConfig c = config;
  if (c.update_every == 0) c.update_every = default_update_every(c.preset);
  validate(c);
  run.cfg = c;
  parse_agent(c.agent, &run.spec);
  kitchen::parse_task(c.task, &run.task);
  nets::ModelConfig net = net_config(c.preset);
  net.patch = c.patch;
  LearnerConfig lc = learner_config_for(net);
  lc.adam.lr = c.lr;
  lc.tau = c.target_tau;
  lc.q_init = c.q_init;
  lc.model.temperature = c.model_temperature;
  lc.sil_return_bound = c.sil_return_bound;
  run.learner = std::make_unique<Learner>(net, run.spec, lc, c.seed);
  env_init(run.env, run.task, c.patch);
  env_init(run.eval_env, run.task, c.patch);
  const ReplayLayout layout = env_layout(run.env, uses_pixels(run.spec), !uses_pixels(run.spec));
  replay_init(run.main, layout, c.replay_frames,
              static_cast<std::uint64_t>(c.replay_frames) * kObjectsPerFrameBudget, "replay");
  replay_init(run.sil, layout, c.sil_frames,
              static_cast<std::uint64_t>(c.sil_frames) * kObjectsPerFrameBudget, "sil replay");
  run.st = TrainState{};
  run.st.episode_seeds = c.seed ^ 0x657069736f646573ull;  // "episodes"
  run.st.explore = engine::Rng::from_seed(c.seed, 0x6578706c6f7265ull /* "explore" */);
}

void start_episode(Run& run) {
  const std::uint64_t seed = next_seed(run.st.episode_seeds);
  env_reset(run.env, seed);
  if (run.episodes) kitchen::episode_log_begin(*run.episodes, seed);  // episode log hook
  run.st.episode_start = replay_begin(run.main, env_frame(run.env));
  run.st.episode_return = 0.0;
}

// Runs `frames` evaluation frames with epsilon-greedy actions; only finished episodes
// count (an episode cut by the frame budget is dropped, and is not logged). With a log,
// each finished episode is appended as an evaluation record of training step `step`.
EvalResult run_eval(Learner& L, Env& env, std::uint64_t frames, std::uint64_t episodes_max,
                    std::uint64_t seed, float epsilon, kitchen::EpisodeLog* log = nullptr,
                    std::uint64_t step = 0) {
  constexpr kitchen::EpisodeKind kEval = kitchen::EpisodeKind::Evaluation;
  EvalResult r;
  engine::Rng rng = engine::Rng::from_seed(seed, 0x6576616cull);
  std::uint64_t seeds = seed;
  auto reset = [&] {
    const std::uint64_t s = next_seed(seeds);
    env_reset(env, s);
    if (log != nullptr) kitchen::episode_log_begin(*log, s, kEval);
  };
  reset();
  double ret = 0.0, ret_sum = 0.0;
  while ((frames == 0 || r.frames < frames) && (episodes_max == 0 || r.episodes < episodes_max)) {
    const kitchen::Action a = decode_action(act(L, env_frame(env), epsilon, rng));
    if (log != nullptr) kitchen::episode_log_action(*log, a, kEval);
    const kitchen::StepResult s = env_step(env, a);
    ++r.frames;
    ret += s.reward;
    if (s.done) {
      if (log != nullptr) kitchen::episode_log_end(*log, kitchen::hash(*env.data), kEval, step);
      ++r.episodes;
      r.successes += s.success ? 1 : 0;
      ret_sum += ret;
      ret = 0.0;
      reset();
    }
  }
  r.success_rate = r.episodes > 0 ? static_cast<double>(r.successes) / r.episodes : 0.0;
  r.mean_return = r.episodes > 0 ? ret_sum / r.episodes : 0.0;
  return r;
}

std::string join(const std::string& dir, const char* name) {
  return dir + "/" + name;
}

void write_header(const Run& run, Writer& w) {
  w.bytes(kMagic, sizeof kMagic);
  w.pod(kRunVersion);
  w.pod(engine::build_fingerprint().hash);
  const TrainConfig& c = run.cfg;
  w.str(c.task);
  w.str(c.agent);
  w.str(c.preset);
  w.pod(c.seed);
  w.pod(c.steps);
  w.pod(c.eval_every);
  w.pod(c.eval_frames);
  w.pod(c.eval_epsilon);
  w.pod(c.learn_start);
  w.pod(c.update_every);
  w.pod(c.epsilon);
  w.pod(c.lr);
  w.pod(c.target_tau);
  w.pod(c.q_init);
  w.pod(c.model_temperature);
  w.pod(static_cast<std::uint8_t>(c.sil_return_bound ? 1 : 0));
  w.pod(c.replay_frames);
  w.pod(c.sil_frames);
  w.pod(c.patch);
  w.section_end();
}

TrainConfig read_header(Reader& r, std::uint32_t* version_out = nullptr) {
  char magic[8];
  r.bytes(magic, sizeof magic);
  if (std::memcmp(magic, kMagic, sizeof magic) != 0)
    throw FormatError(r.path() + ": not a loadkit run checkpoint");
  std::uint32_t version = 0;
  r.pod(&version);
  if (version < kOldestReadVersion || version > kRunVersion)
    throw FormatError(r.path() + ": checkpoint version " + std::to_string(version) +
                      ", this binary reads " + std::to_string(kOldestReadVersion) + " to " +
                      std::to_string(kRunVersion));
  std::uint64_t fp = 0;
  r.pod(&fp);
  if (fp != engine::build_fingerprint().hash)
    throw FormatError(r.path() + ": written by another build (fingerprint " + engine::hex64(fp) +
                      ", this binary " + engine::hex64(engine::build_fingerprint().hash) + ")");
  TrainConfig c;
  c.task = r.str(64);
  c.agent = r.str(64);
  c.preset = r.str(64);
  r.pod(&c.seed);
  r.pod(&c.steps);
  r.pod(&c.eval_every);
  r.pod(&c.eval_frames);
  r.pod(&c.eval_epsilon);
  r.pod(&c.learn_start);
  r.pod(&c.update_every);
  r.pod(&c.epsilon);
  r.pod(&c.lr);
  r.pod(&c.target_tau);
  r.pod(&c.q_init);
  r.pod(&c.model_temperature);
  if (version >= 7) {
    std::uint8_t bound = 0;
    r.pod(&bound);
    if (bound > 1) throw FormatError(r.path() + ": malformed configuration (sil_return_bound)");
    c.sil_return_bound = bound != 0;
  }
  r.pod(&c.replay_frames);
  r.pod(&c.sil_frames);
  r.pod(&c.patch);
  r.section_end();
  if (version_out != nullptr) *version_out = version;
  try {
    validate(c);
  } catch (const std::invalid_argument& e) {
    throw FormatError(r.path() + ": malformed configuration (" + e.what() + ")");
  }
  return c;
}

// The open training episode of the log, field by field (OpenEpisode has padding).
void save_open_episode(const kitchen::OpenEpisode& e, Writer& w) {
  w.pod(e.seed);
  w.pod(static_cast<std::int32_t>(e.num_actions));
  w.pod(static_cast<std::uint8_t>(e.open ? 1 : 0));
  w.bytes(e.actions, sizeof(kitchen::Action) * static_cast<std::size_t>(e.num_actions));
}
void load_open_episode(kitchen::OpenEpisode& e, Reader& r) {
  std::int32_t n = 0;
  std::uint8_t is_open = 0;
  r.pod(&e.seed);
  r.pod(&n);
  r.pod(&is_open);
  if (n < 0 || n > kitchen::kMaxEpisodeActions || is_open > 1)
    throw FormatError(r.path() + ": malformed open episode");
  e.num_actions = n;
  e.open = is_open != 0;
  r.bytes(e.actions, sizeof(kitchen::Action) * static_cast<std::size_t>(n));
}

// sums: the two buffers' summaries when storage is Rebuilt (else unused).
void write_checkpoint(const Run& run, const kitchen::OpenEpisode& open, ReplayStorage storage,
                      const std::string& path, const ReplaySummary* sums = nullptr) {
  Writer w;
  w.open(path);
  write_header(run, w);
  learner_save(*run.learner, w);
  w.section_end();
  save_state(run.st, w);
  w.bytes(run.env.data.get(), sizeof(kitchen::Data));
  save_open_episode(open, w);
  w.pod(storage);
  if (storage == ReplayStorage::Rebuilt) {
    w.pod(sums[0]);
    w.pod(sums[1]);
  }
  w.section_end();
  if (storage == ReplayStorage::Stored) {
    replay_save(run.main, w);
    w.section_end();
    replay_save(run.sil, w);
    w.section_end();
  }
  w.commit();
}

void save_checkpoint(const Run& run) {
  if (run.cfg.out.empty()) return;
  write_checkpoint(run, run.episodes->episode[static_cast<int>(kitchen::EpisodeKind::Training)],
                   ReplayStorage::Stored, join(run.cfg.out, "checkpoint.bin"));
}

// Checkpoints the run at its current step. The episode log's record count goes into the
// state first: a resume truncates the log to it, so the two must be written together or
// the resumed log repeats or drops records.
void checkpoint_at_current_step(Run& run) {
  if (run.episodes) run.st.logged_episodes = run.episodes->next_index;
  save_checkpoint(run);
}

void append_row(const Run& run, const MetricsRow& row) {
  if (run.cfg.out.empty()) return;
  const std::string path = join(run.cfg.out, "metrics.csv");
  std::FILE* f = std::fopen(path.c_str(), "ab");
  if (f == nullptr) throw FormatError("cannot append to " + path);
  const std::string line = format_row(row);
  std::fwrite(line.data(), 1, line.size(), f);
  std::fclose(f);
}

std::string config_text(const TrainConfig& c) {
  std::ostringstream o;
  o << "task " << c.task << "\nagent " << c.agent << "\npreset " << c.preset << "\nseed " << c.seed
    << "\nsteps " << c.steps << "\neval_every " << c.eval_every << "\neval_frames " << c.eval_frames
    << "\neval_epsilon " << c.eval_epsilon << "\nlearn_start " << c.learn_start << "\nupdate_every "
    << c.update_every << "\nepsilon " << c.epsilon.start << " -> " << c.epsilon.end << " over "
    << c.epsilon.fraction << " of the steps\nlr " << c.lr << "\ntarget_tau " << c.target_tau
    << "\nq_init " << c.q_init << "\nmodel_temperature " << c.model_temperature
    << "\nsil_return_bound " << (c.sil_return_bound ? 1 : 0) << "\nreplay_frames "
    << c.replay_frames << "\nsil_frames " << c.sil_frames << "\npatch " << c.patch << "\n";
  return o.str();
}

std::string fmt_duration(double s) {
  char b[32];
  const long t = static_cast<long>(s);
  if (t >= 3600)
    std::snprintf(b, sizeof b, "%ldh%02ldm", t / 3600, (t / 60) % 60);
  else
    std::snprintf(b, sizeof b, "%ldm%02lds", t / 60, t % 60);
  return b;
}

void print_progress(const Run& run, bool tty, double sps) {
  const std::uint64_t total = run.cfg.steps, step = run.st.step;
  const double frac = total > 0 ? static_cast<double>(step) / total : 1.0;
  const double eta = sps > 0 ? static_cast<double>(total - step) / sps : 0.0;
  if (tty) {
    char bar[31];
    const int filled = static_cast<int>(frac * 30);
    for (int i = 0; i < 30; ++i) bar[i] = i < filled ? '#' : '.';
    bar[30] = 0;
    std::fprintf(stderr, "\r[%s] %3.0f%% %llu/%llu  %.0f steps/s  eta %s  eval success %.2f  ", bar,
                 frac * 100, static_cast<unsigned long long>(step),
                 static_cast<unsigned long long>(total), sps, fmt_duration(eta).c_str(),
                 run.st.last_eval_success);
  } else {
    std::fprintf(stderr, "step %llu/%llu (%.0f%%)  %.0f steps/s  eta %s  eval success %.3f\n",
                 static_cast<unsigned long long>(step), static_cast<unsigned long long>(total),
                 frac * 100, sps, fmt_duration(eta).c_str(), run.st.last_eval_success);
  }
  std::fflush(stderr);
}

// saved_step: the step of the run's checkpoint on disk (kNoCheckpoint for a new run), so
// a stop writes one only when the state has moved past it.
inline constexpr std::uint64_t kNoCheckpoint = ~0ull;
TrainResult loop(Run& run, std::uint64_t saved_step) {
  const TrainConfig& c = run.cfg;
  Learner& L = *run.learner;
  TrainState& st = run.st;
  const bool tty = c.progress && isatty(2) != 0;
  double seg_start = now_seconds(), seg_steps = 0, last_print = seg_start;
  double sps = 0.0;
  while (st.step < c.steps) {
    if (g_stop_signal != 0) break;  // at a step boundary: the state is one a checkpoint holds
    // act, step, store
    const float eps = epsilon_at(c.epsilon, st.step, c.steps);
    const int a = act(L, env_frame(run.env), eps, st.explore);
    const kitchen::Action action = decode_action(a);
    if (run.episodes) kitchen::episode_log_action(*run.episodes, action);  // episode log hook
    const kitchen::StepResult r = env_step(run.env, action);
    replay_step(run.main, action.type, action.target, r.reward, r.success, env_frame(run.env));
    st.episode_return += r.reward;
    ++st.step;
    seg_steps += 1;
    if (r.done) {
      // episode log hook: one appended record per finished episode
      if (run.episodes)
        kitchen::episode_log_end(*run.episodes, kitchen::hash(*run.env.data),
                                 kitchen::EpisodeKind::Training, st.step);
      ++st.episodes;
      if (r.success) {
        ++st.successes;
        replay_copy_episode(run.main, st.episode_start, run.sil);
      }
      start_episode(run);
    }
    // learn
    if (st.step >= c.learn_start && st.step % static_cast<std::uint64_t>(c.update_every) == 0) {
      const UpdateStats u = update(L, run.main, run.sil);
      st.loss_sum += u.td_loss;
      st.aux_sum += u.aux_loss;
      ++st.loss_n;
    }
    if (c.on_step) c.on_step(st.step);
    if (c.progress && tty && (st.step & 63) == 0) {
      const double t = now_seconds();
      if (t - last_print > 0.5) {
        sps = seg_steps / (t - seg_start);
        print_progress(run, true, sps);
        last_print = t;
      }
    }
    // evaluate, record, checkpoint
    if (st.step % c.eval_every == 0 || st.step == c.steps) {
      const double t = now_seconds();
      st.seconds += t - seg_start;
      sps = seg_steps / std::max(1e-9, t - seg_start);
      const std::uint64_t eval_seed = engine::hash_combine(c.seed, st.evals + 1);
      const EvalResult e = run_eval(L, run.eval_env, c.eval_frames, 0, eval_seed, c.eval_epsilon,
                                    run.episodes.get(), st.step);
      MetricsRow row;
      row.step = st.step;
      row.eval_success = e.success_rate;
      row.eval_return = e.mean_return;
      row.eval_episodes = e.episodes;
      row.train_episodes = st.episodes;
      row.train_successes = st.successes;
      row.updates = L.updates;
      row.epsilon = eps;
      row.td_loss = st.loss_n > 0 ? st.loss_sum / st.loss_n : 0.0;
      row.aux_loss = st.loss_n > 0 ? st.aux_sum / st.loss_n : 0.0;
      row.steps_per_sec = sps;
      st.loss_sum = st.aux_sum = 0.0;
      st.loss_n = 0;
      ++st.evals;
      st.last_eval_success = e.success_rate;
      if (e.success_rate > st.max_eval_success) st.max_eval_success = e.success_rate;
      append_row(run, row);
      checkpoint_at_current_step(run);
      saved_step = st.step;
      if (c.progress) {
        if (tty) std::fputc('\n', stderr);
        print_progress(run, false, sps);
      }
      seg_start = now_seconds();
      seg_steps = 0;
    }
  }
  TrainResult res;
  if (st.step < c.steps) {  // stopped by a signal: checkpoint here, no summary
    st.seconds += now_seconds() - seg_start;
    if (st.step != saved_step) checkpoint_at_current_step(run);
    res.stopped_by = g_stop_signal;
  }
  res.steps = st.step;
  res.episodes = st.episodes;
  res.successes = st.successes;
  res.updates = L.updates;
  res.max_eval_success = st.max_eval_success;
  res.last_eval_success = st.last_eval_success;
  res.weights_hash = weights_hash(L);
  res.seconds = st.seconds;
  if (!c.out.empty() && res.stopped_by == 0) {
    char line[512];
    std::snprintf(line, sizeof line,
                  "done: task %s agent %s preset %s seed %llu steps %llu episodes %llu "
                  "max eval success %.3f final %.3f updates %llu train time %.0f s weights %s\n",
                  c.task.c_str(), c.agent.c_str(), c.preset.c_str(),
                  static_cast<unsigned long long>(c.seed), static_cast<unsigned long long>(st.step),
                  static_cast<unsigned long long>(st.episodes), st.max_eval_success,
                  st.last_eval_success, static_cast<unsigned long long>(L.updates), st.seconds,
                  engine::hex64(res.weights_hash).c_str());
    write_file_atomic(join(c.out, "summary.txt"), line);
  }
  return res;
}

void make_dir(const std::string& dir) {
  std::string p;
  for (std::size_t i = 0; i <= dir.size(); ++i) {
    if (i == dir.size() || dir[i] == '/') {
      if (!p.empty()) mkdir(p.c_str(), 0755);
    }
    if (i < dir.size()) p += dir[i];
  }
  struct stat sb;
  if (stat(dir.c_str(), &sb) != 0 || !S_ISDIR(sb.st_mode))
    throw FormatError("cannot create run directory " + dir);
}

// Keeps the header and the rows up to `step` (rows written after the last checkpoint by a
// run that was killed are dropped: the resumed run writes them again, identically).
void truncate_metrics(const std::string& path, std::uint64_t step) {
  std::ifstream in(path);
  if (!in) throw FormatError("cannot read " + path);
  std::string line, out;
  bool first = true;
  while (std::getline(in, line)) {
    if (first) {
      out += line + "\n";
      first = false;
      continue;
    }
    if (line.empty()) continue;
    const unsigned long long s = std::strtoull(line.c_str(), nullptr, 10);
    if (s <= step) out += line + "\n";
  }
  write_file_atomic(path, out);
}

}  // namespace

TrainConfig read_run_header(Reader& r) {
  return read_header(r);
}

nets::ModelConfig net_config(const std::string& preset) {
  if (preset == "tiny") {
    nets::ModelConfig c;
    c.preset = "tiny";
    c.ego.convs.push_back({4, 8, 8, 0});  // 84 -> 10
    c.ego.fc_out = 16;
    c.obj.convs.push_back({4, 8, 8, 0});  // 32 -> 4
    c.obj.fc_out = 16;
    c.loc_hidden = 16;
    c.loc_out = 16;
    c.oracle_hidden = 16;
    c.q_hidden = 32;
    c.d_k = 8;
    return c;
  }
  return nets::config_by_name(preset.c_str());
}

void validate(const TrainConfig& c) {
  kitchen::TaskId t;
  if (!kitchen::parse_task(c.task, &t))
    throw std::invalid_argument("unknown task '" + c.task + "' (expected one of " +
                                kitchen::task_list() + ")");
  AgentSpec s;
  if (!parse_agent(c.agent, &s))
    throw std::invalid_argument("unknown agent '" + c.agent + "' (expected one of " + agent_list() +
                                ")");
  if (c.preset != "paper" && c.preset != "compact" && c.preset != "tiny")
    throw std::invalid_argument("unknown preset '" + c.preset + "' (expected paper|compact|tiny)");
  if (c.steps == 0 || c.eval_every == 0)
    throw std::invalid_argument("steps and eval-every must be > 0");
  // 0 = the preset's default_update_every (resolved when the run is built)
  if (c.update_every < 0) throw std::invalid_argument("update-every must be >= 1");
  if (c.patch != 32 && c.patch != 64) throw std::invalid_argument("patch must be 32 or 64");
  if (c.replay_frames < 1024 || c.sil_frames < 1024)
    throw std::invalid_argument("replay and SIL buffers need at least 1024 frames");
  if (!(c.eval_epsilon >= 0.0f && c.eval_epsilon <= 1.0f) ||
      !(c.epsilon.fraction >= 0.0f && c.epsilon.fraction <= 1.0f))
    throw std::invalid_argument("epsilon values must lie in [0, 1]");
  if (!(c.lr > 0.0f && c.lr < 1.0f)) throw std::invalid_argument("lr must lie in (0, 1)");
  if (!(c.target_tau > 0.0f && c.target_tau <= 1.0f))
    throw std::invalid_argument("target-tau must lie in (0, 1]");
  if (!(c.model_temperature > 0.0f && c.model_temperature <= 100.0f))
    throw std::invalid_argument("model-temperature must lie in (0, 100]");
  if (!(c.q_init >= -1000.0f && c.q_init <= 1000.0f))
    throw std::invalid_argument("q-init must lie in [-1000, 1000]");
}

// Training-episode log (kitchen/trace.h): seed, actions and final Data hash of every
// training episode in OUT/episodes.bin, so `loadkit replay OUT --episode K` replays it.
kitchen::TraceHeader episode_log_header(const Run& run) {
  kitchen::TraceHeader h = kitchen::trace_header(run.task, run.env.model->cfg, 0);
  h.patch_size = run.cfg.patch;
  h.policy = kitchen::TracePolicy::Agent;
  std::snprintf(h.agent, sizeof h.agent, "%s", run.cfg.agent.c_str());
  std::snprintf(h.preset, sizeof h.preset, "%s", run.cfg.preset.c_str());
  return h;
}
void open_episode_log(Run& run, std::uint32_t keep) {
  run.episodes = std::make_unique<kitchen::EpisodeLog>();
  kitchen::episode_log_open(*run.episodes, join(run.cfg.out, "episodes.bin"),
                            episode_log_header(run), keep);
}

TrainResult train(const TrainConfig& c) {
  // a new run would truncate the directory's metrics and episode log: refuse, do not lose them
  struct stat sb;
  if (!c.out.empty() && stat(join(c.out, "checkpoint.bin").c_str(), &sb) == 0)
    throw std::invalid_argument(c.out +
                                " already holds a run (checkpoint.bin): continue it with "
                                "--resume " +
                                c.out + ", or delete it or choose another --out");
  Run run;
  build_run(run, c);
  if (!c.out.empty()) {
    make_dir(c.out);
    write_file_atomic(join(c.out, "config.txt"), config_text(run.cfg));  // defaults resolved
    write_file_atomic(join(c.out, "metrics.csv"), metrics_header());
    open_episode_log(run, /*keep=*/0);
  }
  start_episode(run);
  return loop(run, kNoCheckpoint);
}

namespace {

// Hands the run's logged training episodes (records before logged_episodes) to f, in
// order; throws FormatError (one line) when the log cannot be read or is short.
template <class F>
void for_each_training_episode(const Run& run, const std::string& log_path, F&& f) {
  kitchen::TraceHeader h;
  std::string err;
  if (!kitchen::for_each_logged_episode(
          log_path, static_cast<std::uint32_t>(run.st.logged_episodes), &h,
          [&](const kitchen::LoggedEpisode& e) {
            if (e.kind == kitchen::EpisodeKind::Training) f(e);
          },
          &err))
    throw FormatError(err);
}

// Re-simulates the run's training episodes from its log (records before
// logged_episodes; evaluation records never touch the replay), then the open episode,
// pushing each buffer's frames from its summary's oldest frame on, as loop() pushed them:
// replay_step per action into the main buffer, and a successful episode into the SIL
// buffer (played a second time here rather than copied, because the main buffer may not
// hold all of it). Each episode must end at its last action in its recorded state, so a
// log that is not this run's stops at the first episode that differs; the caller compares
// the buffers with the summaries. Leaves run.env at the open episode's last step.
// Returns the seconds it took.
double rebuild_replay(Run& run, const std::string& log_path, const kitchen::OpenEpisode& open,
                      const ReplaySummary& main_sum, const ReplaySummary& sil_sum) {
  const double t0 = now_seconds();
  auto start_at = [](Replay& r, const ReplaySummary& sum) {
    replay_clear(r);
    if (sum.record == kNoFrames) return;
    r.head = r.tail = sum.tail;
    r.obj_head = sum.obj_begin;
  };
  start_at(run.main, main_sum);
  start_at(run.sil, sil_sum);
  auto fail = [&](const std::string& why) {
    throw FormatError(log_path + ": " + why + "; the log does not rebuild this run's replay");
  };
  constexpr std::uint64_t kNone = ~0ull;
  // the first frame of the episode in `record` that a buffer holds
  auto first_held = [](const ReplaySummary& sum, std::uint64_t record) {
    if (sum.record == kNoFrames || record < sum.record) return kNone;
    return record == sum.record ? sum.frame : 0;
  };
  // one episode from its reset, frames from `from` on pushed into `into`; false when an
  // action ends it before its last one
  std::uint64_t open_start = kNone;
  auto play = [&](std::uint64_t seed, const kitchen::Action* actions, std::size_t n, Replay& into,
                  std::uint64_t from, kitchen::StepResult* last) {
    env_reset(run.env, seed);
    if (from == 0) open_start = replay_begin(into, env_frame(run.env));
    for (std::size_t i = 0; i < n; ++i) {
      if (i > 0 && last->done) return false;
      const kitchen::Action a = actions[i];
      if (a.type >= kitchen::kNumActionTypes) return false;
      *last = env_step(run.env, a);
      if (i + 1 == from) replay_begin(into, env_frame(run.env));
      if (from != kNone && i + 1 > from)
        replay_step(into, a.type, a.target, last->reward, last->success, env_frame(run.env));
    }
    return true;
  };
  const std::uint64_t first = std::min(main_sum.record, sil_sum.record);
  std::uint64_t last_step = 0;  // the training step at which the last logged episode ended
  for_each_training_episode(run, log_path, [&](const kitchen::LoggedEpisode& e) {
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

bool matches(const Replay& r, const ReplaySummary& sum) {
  return replay_hash(r) == sum.hash && r.evicted_early == sum.evicted_early;
}

// The summaries of the buffers as loaded from a full checkpoint: where each one's oldest
// live frame comes from, found by walking the log's training episodes back from the open
// one (main buffer: every episode, 1 + actions frames each; SIL buffer: the successful
// ones, which a forward simulation of the log finds). Throws when the log begins after a
// buffer's oldest frame.
void summarize_for_rebuild(Run& run, const std::string& log_path, ReplaySummary sums[2]) {
  struct Episode {
    std::uint64_t index, frames;
    bool success;
  };
  std::vector<Episode> episodes;
  const auto saved = std::make_unique<kitchen::Data>(*run.env.data);
  for_each_training_episode(run, log_path, [&](const kitchen::LoggedEpisode& e) {
    env_reset(run.env, e.seed);
    kitchen::StepResult last{};
    for (const kitchen::Action& a : e.actions) last = env_step(run.env, a);
    episodes.push_back({e.index, 1 + e.actions.size(), last.success});
  });
  *run.env.data = *saved;
  const Replay* buffers[2] = {&run.main, &run.sil};
  for (int b = 0; b < 2; ++b) {
    const Replay& r = *buffers[b];
    ReplaySummary& sum = sums[b];
    sum.hash = replay_hash(r);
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

// A run directory's checkpoint, loaded into `run`; a slim checkpoint's replay is rebuilt
// from the directory's episodes.bin and checked against the checkpoint's summaries.
struct LoadedRun {
  kitchen::OpenEpisode open;
  ReplayStorage storage = ReplayStorage::Stored;
  ReplaySummary sums[2];       // read from a slim checkpoint
  double rebuild_seconds = 0;  // 0 unless rebuilt
};

void load_run(Run& run, const std::string& run_dir, TrainConfig c, std::uint32_t version, Reader& r,
              LoadedRun& out) {
  c.out = run_dir;
  build_run(run, c);
  learner_load(*run.learner, r);
  r.section_end();
  load_state(run.st, r);
  auto saved = std::make_unique<kitchen::Data>();
  r.bytes(saved.get(), sizeof(kitchen::Data));
  load_open_episode(out.open, r);
  if (version >= 8) {
    r.pod(&out.storage);
    if (out.storage != ReplayStorage::Stored && out.storage != ReplayStorage::Rebuilt)
      throw FormatError(r.path() + ": malformed replay storage");
    if (out.storage == ReplayStorage::Rebuilt) {
      r.pod(&out.sums[0]);
      r.pod(&out.sums[1]);
    }
  }
  r.section_end();
  if (out.storage == ReplayStorage::Stored) {
    replay_load(run.main, r);
    r.section_end();
    replay_load(run.sil, r);
    r.section_end();
  } else {
    if (c.progress)
      std::fprintf(stderr, "resume: rebuilding the replay from %llu logged episodes\n",
                   static_cast<unsigned long long>(run.st.logged_episodes));
    const std::string log = join(run_dir, "episodes.bin");
    out.rebuild_seconds = rebuild_replay(run, log, out.open, out.sums[0], out.sums[1]);
    if (!matches(run.main, out.sums[0]) || !matches(run.sil, out.sums[1]))
      throw FormatError(log + ": the rebuilt replay differs from the checkpoint's summary");
    if (kitchen::hash(*run.env.data) != kitchen::hash(*saved))
      throw FormatError(log + ": the rebuilt kitchen state differs from the checkpoint's");
  }
  *run.env.data = *saved;
}

}  // namespace

void install_stop_signals() {
  struct sigaction sa {};
  sa.sa_handler = request_stop;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = SA_RESETHAND;  // a second signal takes its default action: the process ends
  for (const int sig : {SIGINT, SIGTERM}) {
    struct sigaction old {};
    sigaction(sig, nullptr, &old);
    // a signal the parent set to be ignored stays ignored (a shell's background job ignores
    // SIGINT, so a Ctrl-C meant for the foreground does not stop it)
    if (old.sa_handler != SIG_IGN) sigaction(sig, &sa, nullptr);
  }
}

TrainResult resume(const std::string& run_dir, const std::function<void(std::uint64_t)>& on_step,
                   std::uint64_t steps, bool progress) {
  const std::string path = join(run_dir, "checkpoint.bin");
  Reader r(path);
  std::uint32_t version = 0;
  TrainConfig c = read_header(r, &version);
  c.on_step = on_step;
  c.progress = progress;
  Run run;
  LoadedRun loaded;
  load_run(run, run_dir, c, version, r, loaded);
  if (steps != 0) {
    if (steps < run.st.step)
      throw std::invalid_argument("--steps " + std::to_string(steps) + " is below the " +
                                  std::to_string(run.st.step) + " steps already taken");
    run.cfg.steps = steps;  // a longer budget: the epsilon schedule stretches with it
    write_file_atomic(join(run_dir, "config.txt"), config_text(run.cfg));
  }
  env_observe(run.env);
  truncate_metrics(join(run_dir, "metrics.csv"), run.st.step);
  // keeps the records written before the checkpoint (later ones are played again) and
  // continues the training episode that was open then, so the log has no gap and no repeat
  open_episode_log(run, static_cast<std::uint32_t>(run.st.logged_episodes));
  run.episodes->episode[static_cast<int>(kitchen::EpisodeKind::Training)] = loaded.open;
  return loop(run, run.st.step);
}

SlimResult slim_checkpoint(const std::string& run_dir, const std::string& out_dir) {
  namespace fs = std::filesystem;
  const std::string path = join(run_dir, "checkpoint.bin");
  SlimResult res;
  std::error_code size_ec;  // before reading: a running run may replace the file meanwhile
  res.full_bytes = std::filesystem::file_size(path, size_ec);
  Run run;
  LoadedRun loaded;
  {
    Reader r(path);
    std::uint32_t version = 0;
    TrainConfig c = read_header(r, &version);
    c.progress = false;
    load_run(run, run_dir, c, version, r, loaded);
  }
  const std::string log = join(run_dir, "episodes.bin");
  if (loaded.storage == ReplayStorage::Stored) {
    // prove the log rebuilds what the checkpoint holds before leaving the contents out
    summarize_for_rebuild(run, log, loaded.sums);
    const auto saved = std::make_unique<kitchen::Data>(*run.env.data);
    res.rebuild_seconds = rebuild_replay(run, log, loaded.open, loaded.sums[0], loaded.sums[1]);
    if (!matches(run.main, loaded.sums[0]) || !matches(run.sil, loaded.sums[1]) ||
        kitchen::hash(*run.env.data) != kitchen::hash(*saved))
      throw FormatError(log + ": the rebuilt replay differs from the one in " + path +
                        "; the log does not rebuild this run's replay");
  } else {
    res.rebuild_seconds = loaded.rebuild_seconds;
  }
  make_dir(out_dir);
  std::error_code ec;
  const bool in_place = fs::equivalent(run_dir, out_dir, ec);
  if (!in_place) {
    // a resumable run directory: the options, the rows and log records up to the checkpoint
    std::ifstream cfg(join(run_dir, "config.txt"));
    if (!cfg) throw FormatError("cannot read " + join(run_dir, "config.txt"));
    write_file_atomic(join(out_dir, "config.txt"),
                      std::string(std::istreambuf_iterator<char>(cfg), {}));
    std::ifstream rows(join(run_dir, "metrics.csv"));
    if (!rows) throw FormatError("cannot read " + join(run_dir, "metrics.csv"));
    write_file_atomic(join(out_dir, "metrics.csv"),
                      std::string(std::istreambuf_iterator<char>(rows), {}));
    truncate_metrics(join(out_dir, "metrics.csv"), run.st.step);
    const std::string out_log = join(out_dir, "episodes.bin"), tmp = out_log + ".tmp";
    fs::copy_file(log, tmp, fs::copy_options::overwrite_existing, ec);
    if (ec) throw FormatError("cannot write " + tmp + ": " + ec.message());
    kitchen::EpisodeLog trim;  // keeps the records the checkpoint counts, drops the rest
    kitchen::episode_log_open(trim, tmp, episode_log_header(run),
                              static_cast<std::uint32_t>(run.st.logged_episodes));
    kitchen::episode_log_close(trim);
    fs::rename(tmp, out_log, ec);
    if (ec) throw FormatError("cannot rename " + tmp + ": " + ec.message());
  }
  write_checkpoint(run, loaded.open, ReplayStorage::Rebuilt, join(out_dir, "checkpoint.bin"),
                   loaded.sums);
  res.step = run.st.step;
  res.episodes = run.st.logged_episodes;
  res.slim_bytes = fs::file_size(join(out_dir, "checkpoint.bin"), ec);
  return res;
}

EvalResult evaluate_checkpoint(const std::string& checkpoint, std::uint64_t episodes,
                               std::uint64_t seed, float epsilon) {
  if (episodes < 1 || episodes > 1000000)
    throw std::invalid_argument("episodes must be in [1, 1000000]");
  if (!(epsilon >= 0.0f && epsilon <= 1.0f))
    throw std::invalid_argument("epsilon must lie in [0, 1]");
  const std::unique_ptr<CheckpointAgent> p = load_checkpoint_agent(checkpoint);
  Env env;
  env_init(env, p->task, p->cfg.patch);
  return run_eval(*p->learner, env, 0, episodes, seed, epsilon);
}

int default_update_every(const std::string& preset) {
  return preset == "compact" ? 8 : 4;
}

TrainBench bench_train(const TrainConfig& cfg, std::uint64_t timed_steps) {
  TrainConfig c = cfg;
  if (c.update_every == 0) c.update_every = default_update_every(c.preset);
  c.out.clear();
  c.progress = false;
  c.steps = c.learn_start + timed_steps + 1;
  c.eval_every = c.steps + 1;
  Run run;
  build_run(run, c);
  start_episode(run);
  Learner& L = *run.learner;
  TrainState& st = run.st;
  TrainBench b;
  double update_seconds = 0.0;
  std::uint64_t update_allocs = 0;
  auto one_step = [&](bool timed) {
    const float eps = epsilon_at(c.epsilon, st.step, c.steps);
    const int a = act(L, env_frame(run.env), eps, st.explore);
    const kitchen::Action action = decode_action(a);
    const kitchen::StepResult r = env_step(run.env, action);
    replay_step(run.main, action.type, action.target, r.reward, r.success, env_frame(run.env));
    ++st.step;
    if (r.done) {
      if (r.success) replay_copy_episode(run.main, st.episode_start, run.sil);
      start_episode(run);
    }
    if (st.step >= c.learn_start && st.step % static_cast<std::uint64_t>(c.update_every) == 0) {
      const std::uint64_t a0 = arena::counted_allocations();
      const double t0 = now_seconds();
      const UpdateStats u = update(L, run.main, run.sil);
      if (timed) {
        b.aux_loss += u.aux_loss;
        b.aux_capped += u.aux_capped;
        b.td_loss += u.td_loss;
        b.grad_norm += u.grad_norm;
        b.from_sil += u.from_sil;
        b.bound_lifts += u.bound_lifts;
        update_seconds += now_seconds() - t0;
        update_allocs += arena::counted_allocations() - a0;
        ++b.updates;
      }
    }
  };
  while (st.step < c.learn_start + static_cast<std::uint64_t>(c.update_every)) one_step(false);
  b.sil_frames = live_frames(run.sil);
  arena::AllocGuard guard;
  const double t0 = now_seconds();
  for (std::uint64_t i = 0; i < timed_steps; ++i) one_step(true);
  const double dt = now_seconds() - t0;
  b.steps = timed_steps;
  b.update_every = c.update_every;
  b.env_steps_per_sec = timed_steps / std::max(1e-9, dt);
  b.ms_per_update = b.updates > 0 ? 1000.0 * update_seconds / b.updates : 0.0;
  b.allocs_per_update = b.updates > 0 ? static_cast<double>(update_allocs) / b.updates : 0.0;
  if (b.updates > 0) {
    b.aux_loss /= static_cast<double>(b.updates);
    b.aux_capped /= static_cast<double>(b.updates);
    b.td_loss /= static_cast<double>(b.updates);
    b.grad_norm /= static_cast<double>(b.updates);
    b.from_sil /= static_cast<double>(b.updates);
    b.bound_lifts /= static_cast<double>(b.updates);
  }
  b.allocs_per_step =
      static_cast<double>(guard.allocations()) / std::max<std::uint64_t>(1, timed_steps);
  return b;
}

std::string metrics_header() {
  return "step,eval_success,eval_return,eval_episodes,train_episodes,train_successes,updates,"
         "epsilon,td_loss,aux_loss,steps_per_sec\n";
}

std::string format_row(const MetricsRow& r) {
  char b[512];
  std::snprintf(b, sizeof b, "%llu,%.6f,%.6f,%llu,%llu,%llu,%llu,%.6f,%.9g,%.9g,%.1f\n",
                static_cast<unsigned long long>(r.step), r.eval_success, r.eval_return,
                static_cast<unsigned long long>(r.eval_episodes),
                static_cast<unsigned long long>(r.train_episodes),
                static_cast<unsigned long long>(r.train_successes),
                static_cast<unsigned long long>(r.updates), r.epsilon, r.td_loss, r.aux_loss,
                r.steps_per_sec);
  return b;
}

}  // namespace agent
