// `loadkit replay`: re-executes a trace (or one logged training episode) and checks it.
//
//   loadkit replay cook.trace                   # "replayed 500 steps, 0 divergences"
//   loadkit replay cook.trace --until 40 --frames out/   # out/step_00000.png ...
//   loadkit replay runs/NAME --episode 12       # record 12 of runs/NAME/episodes.bin
//
// Records of a run's episode log are its training and evaluation episodes, indexed in the
// order they ended; the output names which one it was and its training step.
// A divergence prints the first divergent step with every differing Data element (values
// as hex floats) and exits 1. A trace recorded by another build is refused unless
// --any-build is given (then it is replayed anyway: useful to see where builds differ).
#include <cstdio>
#include <filesystem>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "agent/episode_log.h"
#include "cli/commands.h"
#include "cli/png_write.h"
#include "engine/fingerprint.h"
#include "kitchen/render.h"
#include "kitchen/replay.h"
#include "kitchen/trace.h"
#include "kitchen/trace_file.h"

namespace cli {

namespace {

struct ReplayCliOptions {
  std::string path;
  int until = -1;
  std::string frames;
  int episode = -1;
  bool any_build = false;
};

struct FrameWriter {
  std::string dir;
  std::vector<std::uint8_t> rgb;
};

void write_frame(void* ctx, int step, kitchen::TraceSim& sim) {
  auto* w = static_cast<FrameWriter*>(ctx);
  if (sim.renderer.model != &sim.model) kitchen::renderer_init(sim.renderer, sim.model);
  kitchen::render(sim.model, sim.d, sim.renderer, w->rgb.data());
  char name[32];
  std::snprintf(name, sizeof name, "/step_%05d.png", step);
  write_png(w->dir + name, w->rgb.data(), kitchen::kImageSize, kitchen::kImageSize, 3);
}

void check_build(const kitchen::TraceHeader& h, bool any_build) {
  const std::uint64_t mine = engine::build_fingerprint().hash;
  if (h.fingerprint == mine) return;
  if (!any_build)
    throw Error("recorded by another build (fingerprint " + engine::hex64(h.fingerprint) +
                ", this binary " + engine::hex64(mine) + "); --any-build replays it anyway");
  std::fprintf(stderr, "loadkit: warning: replaying a trace from another build\n");
}

void run_replay(const ReplayCliOptions& o) {
  namespace fs = std::filesystem;
  FrameWriter frames;
  kitchen::ReplayOptions opt;
  opt.until = o.until;
  if (!o.frames.empty()) {
    std::error_code ec;
    fs::create_directories(o.frames, ec);
    if (ec) throw Error("cannot create " + o.frames + ": " + ec.message());
    frames.dir = o.frames;
    frames.rgb.resize(3 * kitchen::kImageSize * kitchen::kImageSize);
    opt.after_step = write_frame;
    opt.ctx = &frames;
  }
  std::error_code ec;
  if (fs::is_directory(o.path, ec)) {
    if (o.episode < 0) throw Error(o.path + " is a run directory: give --episode K");
    const std::string log = (fs::path(o.path) / "episodes.bin").string();
    agent::EpisodeLogHeader lh;
    agent::LoggedEpisode e;
    std::string err;
    if (!agent::read_logged_episode(log, static_cast<std::uint32_t>(o.episode), &lh, &e, &err))
      throw Error(err);
    const kitchen::TraceHeader& h = lh.kitchen;
    check_build(h, o.any_build);
    const kitchen::EpisodeReplay r = agent::replay_logged_episode(lh, e, opt);
    if (!r.match && (o.until < 0 || o.until >= static_cast<int>(e.actions.size())))
      throw Error("episode " + std::to_string(o.episode) + ": replayed " + std::to_string(r.steps) +
                  " steps, final hash " + engine::hex64(r.final_hash) +
                  " differs from the logged " + engine::hex64(e.final_hash));
    std::printf(
        "replayed episode %d of %s (%s episode, %s step %llu): %d steps, %s, final hash %s\n",
        o.episode, kitchen::task_slug(h.task), agent::episode_kind_name(e.kind),
        e.kind == agent::EpisodeKind::Evaluation ? "evaluation at" : "ended at",
        static_cast<unsigned long long>(e.step), r.steps, r.success ? "success" : "no success",
        r.match ? "matches" : "not checked (--until)");
    return;
  }
  if (o.episode >= 0) throw Error("--episode needs a run directory, got " + o.path);
  kitchen::Trace t;
  std::string err;
  if (!kitchen::load_trace(o.path, &t, &err)) throw Error(err);
  check_build(t.header, o.any_build);
  const kitchen::ReplayResult r = kitchen::replay_trace(t, opt);
  if (r.diverged) {
    std::printf("%s", r.report.c_str());
    std::fflush(stdout);
    throw Error("1 divergence: first at step " + std::to_string(r.step));
  }
  std::printf("replayed %d steps, 0 divergences\n", r.steps);
}

}  // namespace

void add_replay_command(CLI::App& app) {
  auto o = std::make_shared<ReplayCliOptions>();
  CLI::App* c = app.add_subcommand("replay", "Re-execute a trace or a logged training episode");
  c->add_option("FILE", o->path, "Trace file, or a run directory with --episode")->required();
  c->add_option("--until", o->until, "Stop after this step")
      ->check(integer(0, kitchen::kMaxTraceSteps));
  c->add_option("--frames", o->frames, "Write each step's frame as DIR/step_NNNNN.png")
      ->check(non_empty());
  c->add_option("--episode", o->episode, "Episode index in RUN/episodes.bin")
      ->check(integer(0, std::numeric_limits<int>::max()));
  c->add_flag("--any-build", o->any_build, "Replay a trace recorded by another build");
  c->callback([o] { run_replay(*o); });
}

}  // namespace cli
