// `loadkit view`: one episode as a self-contained HTML page to step through in a browser
// (agent/episode_view.h, agent/viewer_html.h; docs/viewer.md).
//
//   loadkit view cook.trace --out episode.html [--from 40 --to 80]     # a recorded trace
//   loadkit view runs/NAME --episode 12 --out episode.html   # a logged episode, with the
//                                                            # run's checkpoint's outputs
//   loadkit view runs/NAME --last-evaluation --out e.html    # its last evaluation episode
//   loadkit view --checkpoint runs/NAME/checkpoint.bin --task fill-cup --seed 3 --out e.html
//   loadkit view --diff a.trace b.trace --out diff.html      # side by side, divergence marked
//
// Prints the page's path, its step and image counts and its size.
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "agent/episode_log.h"
#include "agent/episode_view.h"
#include "agent/serialize.h"
#include "agent/viewer_html.h"
#include "cli/commands.h"
#include "cli/png_write.h"
#include "kitchen/replay.h"
#include "kitchen/trace.h"
#include "kitchen/trace_file.h"

namespace cli {

namespace {

struct ViewOptions {
  std::string source, out, checkpoint, task;
  std::vector<std::string> diff;
  int episode = -1, from = 1, to = -1, steps = 500;
  bool last_evaluation = false;
  std::uint64_t seed = 1;
  float epsilon = 0.0f;
};

std::string encode(const std::uint8_t* pixels, int w, int h, int channels) {
  return encode_png(pixels, w, h, channels);
}

kitchen::Trace load_or_throw(const std::string& path) {
  kitchen::Trace t;
  std::string err;
  if (!kitchen::load_trace(path, &t, &err)) throw Error(err);
  return t;
}

agent::ViewDoc view_run_dir(const ViewOptions& o, agent::ViewImages& images,
                            const agent::ViewRange& range) {
  namespace fs = std::filesystem;
  if ((o.episode < 0) == !o.last_evaluation)
    throw Error(o.source + " is a run directory: give --episode K or --last-evaluation");
  const std::string log = (fs::path(o.source) / "episodes.bin").string();
  agent::EpisodeLogHeader h;
  agent::LoggedEpisode e;
  std::string err;
  std::uint32_t index = static_cast<std::uint32_t>(o.episode);
  if (o.last_evaluation) {
    agent::EpisodeLogContents all;
    if (!agent::read_episode_log(log, &all, &err)) throw Error(err);
    bool found = false;
    for (const agent::LoggedEpisode& x : all.episodes) {
      if (x.kind != agent::EpisodeKind::Evaluation) continue;
      index = x.index;
      found = true;
    }
    if (!found) throw Error(log + ": no evaluation episode");
  }
  if (!agent::read_logged_episode(log, index, &h, &e, &err)) throw Error(err);
  const std::string ckpt =
      o.checkpoint.empty() ? (fs::path(o.source) / "checkpoint.bin").string() : o.checkpoint;
  std::unique_ptr<agent::CheckpointAgent> p;
  std::error_code ec;
  if (fs::is_regular_file(ckpt, ec))
    p = agent::load_checkpoint_agent(ckpt);
  else
    std::fprintf(stderr, "loadkit: note: no %s, the page shows no network outputs\n", ckpt.c_str());
  agent::ViewDoc doc;
  doc.runs.push_back(agent::view_logged_episode(images, h, e, p.get(), range));
  doc.title = o.source + ": " + doc.runs[0].title;
  return doc;
}

void run_view(const ViewOptions& o) {
  if (o.from < 1 || (o.to >= 0 && o.to < o.from))
    throw Error("--from must be >= 1 and --to >= --from");
  const int given = (o.source.empty() ? 0 : 1) + (o.diff.empty() ? 0 : 1) +
                    (!o.checkpoint.empty() && o.source.empty() ? 1 : 0);
  if (given != 1)
    throw Error(
        "give one source: a trace, a run directory with --episode, --checkpoint FILE, or "
        "--diff A B");
  const agent::ViewRange range{o.from, o.to};
  agent::ViewImages images(encode);
  agent::ViewDoc doc;
  std::error_code ec;
  if (!o.diff.empty()) {
    const kitchen::Trace a = load_or_throw(o.diff[0]), b = load_or_throw(o.diff[1]);
    const kitchen::TraceDiff d = kitchen::diff_traces(a, b);
    doc.runs.push_back(agent::view_trace(images, a, range));
    doc.runs.push_back(agent::view_trace(images, b, range));
    doc.runs[0].title = "A " + o.diff[0] + ": " + doc.runs[0].title;
    doc.runs[1].title = "B " + o.diff[1] + ": " + doc.runs[1].title;
    doc.title = "diff " + o.diff[0] + " " + o.diff[1];
    doc.diverge_step = d.differs ? d.step : -1;
    doc.diverge_field = d.first_field;
    doc.diverge_report =
        d.header_report +
        (d.differs ? d.report
                   : "traces identical (" + std::to_string(a.steps.size()) + " steps)\n");
  } else if (!o.source.empty() && std::filesystem::is_directory(o.source, ec)) {
    doc = view_run_dir(o, images, range);
  } else if (!o.source.empty()) {
    if (!o.checkpoint.empty())
      throw Error("--checkpoint goes with a run directory or alone, not with a trace");
    if (o.episode >= 0 || o.last_evaluation)
      throw Error("--episode and --last-evaluation need a run directory, got " + o.source);
    doc.runs.push_back(agent::view_trace(images, load_or_throw(o.source), range));
    doc.title = o.source + ": " + doc.runs[0].title;
  } else {
    std::unique_ptr<agent::CheckpointAgent> p = agent::load_checkpoint_agent(o.checkpoint);
    if (!o.task.empty() && parse_task_or_throw(o.task) != p->task)
      throw Error("--task " + o.task + ": the checkpoint's agent was trained on " + p->cfg.task);
    doc.runs.push_back(
        agent::view_checkpoint_episode(images, *p, o.seed, o.steps, o.epsilon, range));
    doc.title = o.checkpoint + ": " + doc.runs[0].title;
  }
  if (doc.runs[0].steps.empty() && (doc.runs.size() < 2 || doc.runs[1].steps.empty()))
    throw Error("no step in --from " + std::to_string(o.from) + " --to " + std::to_string(o.to) +
                " (the episode has " + std::to_string(doc.runs[0].total_steps) + " steps)");
  const int num_images = images.count();
  const std::uint64_t image_bytes = images.bytes();
  doc.images = images.take();
  const std::string html = agent::viewer_html(doc);
  agent::write_file_atomic(o.out, html);
  std::size_t steps = 0;
  for (const agent::ViewRun& r : doc.runs) steps += r.steps.size();
  std::printf("wrote %s: %zu steps, %d images (%.1f KB as PNG), %.2f MB\n", o.out.c_str(), steps,
              num_images, static_cast<double>(image_bytes) / 1024.0,
              static_cast<double>(html.size()) / (1024.0 * 1024.0));
}

}  // namespace

void add_view_command(CLI::App& app) {
  auto o = std::make_shared<ViewOptions>();
  CLI::App* c = app.add_subcommand("view", "Write one episode as an HTML page to step through");
  c->add_option("SOURCE", o->source, "A trace file, or a run directory with --episode");
  c->add_option("--out", o->out, "HTML file to write")->required();
  c->add_option("--episode", o->episode, "Episode index in RUN/episodes.bin");
  c->add_flag("--last-evaluation", o->last_evaluation, "The run's last evaluation episode");
  c->add_option("--checkpoint", o->checkpoint,
                "Play one episode of this checkpoint (or: the run's checkpoint for --episode)");
  c->add_option("--task", o->task, "With --checkpoint: the task (must be the checkpoint's)");
  c->add_option("--seed", o->seed, "With --checkpoint: episode seed (as loadkit explain)");
  c->add_option("--steps", o->steps, "With --checkpoint: step limit")->check(CLI::Range(1, 100000));
  c->add_option("--epsilon", o->epsilon, "With --checkpoint: exploration (0: greedy)")
      ->check(CLI::Range(0.0f, 1.0f));
  c->add_option("--diff", o->diff, "Two traces side by side, the first divergence marked")
      ->expected(2);
  c->add_option("--from", o->from, "First step shown (1-based)");
  c->add_option("--to", o->to, "Last step shown");
  c->callback([o] { run_view(*o); });
}

}  // namespace cli
