// `loadkit dataset`: builds the probe's interaction dataset (agent/dataset.h).
//
//   loadkit dataset --out runs/interactions.lkds                 # the full dataset
//   loadkit dataset --out runs/small.lkds --kitchens 1 --max-sequences 20 --random-samples 50
//   loadkit dataset --out runs/layout1.lkds --layout 1     # the kitchens of layout-1 encoders
//
// Prints the counts beside the paper's, and the dataset hash.
#include <chrono>
#include <cstdio>
#include <string>

#include "agent/dataset.h"
#include "cli/commands.h"

namespace cli {

namespace {

// Largest --random-samples, --max-sequences and --stride: 250 times the paper's 4,000
// random samples; a larger value is a typo (the counts are ints in agent::DatasetConfig).
constexpr std::uint64_t kMaxDatasetItems = 1000000;

struct DatasetOptions {
  std::string out;
  std::uint64_t seed = 1;
  int random_samples = 4000;
  int max_sequences = -1;
  int stride = 1;
  int kitchens = 8;
  int patch = 32;
  int layout = kitchen::kLatestLayout;
  bool no_scripted = false;
};

void run_dataset(const DatasetOptions& o) {
  if (o.out.empty()) throw Error("--out FILE is required");
  agent::DatasetConfig c;
  c.seed = o.seed;
  c.random_samples = o.random_samples;
  c.max_sequences = o.max_sequences;
  c.stride = o.stride;
  c.kitchens = o.kitchens;
  c.patch_size = o.patch;
  c.layout = o.layout;
  c.scripted = !o.no_scripted;
  const auto t0 = std::chrono::steady_clock::now();
  agent::Dataset ds;
  try {
    ds = agent::build_dataset(c);
  } catch (const std::invalid_argument& e) {
    throw Error(e.what());
  }
  agent::save_dataset(o.out, ds);
  const double sec = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const agent::DatasetCounts k = agent::counts(ds);
  std::printf("%-28s %10s %10s\n", "", "loadkit", "paper");
  std::printf("%-28s %10d %10d\n", "unique tasks", k.unique_tasks, 156);
  std::printf("%-28s %10d %10d\n", "task sequences", k.sequences, 1196);
  std::printf("%-28s %10d %10s\n", "  successful", k.successful_sequences, "-");
  std::printf("%-28s %10d %10d\n", "scripted tuples", k.scripted_tuples, 2353);
  std::printf("%-28s %10d %10d\n", "random interaction samples", k.random_samples, 4000);
  std::printf("%-28s %10d %10s\n", "frames", k.frames, "-");
  std::printf("%-28s %10d %10s\n", "object samples", k.objects, "-");
  // sequences and successes per abstract task kind
  int kind_n[agent::kNumTaskKinds] = {}, kind_ok[agent::kNumTaskKinds] = {};
  for (const agent::Sequence& q : ds.sequences) {
    ++kind_n[q.kind];
    kind_ok[q.kind] += q.success;
  }
  std::printf("successful/sequences per kind:");
  for (int i = 0; i < agent::kNumTaskKinds; ++i)
    std::printf(" %s %d/%d", agent::task_kind_name(static_cast<agent::TaskKind>(i)), kind_ok[i],
                kind_n[i]);
  std::printf("\n");
  // label positives: which properties and relations the probe can be scored on
  int props[agent::kNumProperties] = {}, contain[agent::kNumContainment] = {}, cats = 0;
  int per_cat[agent::kNumCategories] = {};
  for (const agent::ObjectSample& s : ds.objects) {
    for (int b = 0; b < agent::kNumProperties; ++b) props[b] += (s.props >> b) & 1;
    for (int b = 0; b < agent::kNumContainment; ++b) contain[b] += (s.contain >> b) & 1;
    ++per_cat[s.category];
  }
  for (int c = 0; c < agent::kNumCategories; ++c) cats += per_cat[c] > 0;
  std::printf("categories present %d/%d; positives:", cats, agent::kNumCategories);
  for (int b = 0; b < agent::kNumProperties; ++b)
    std::printf(" %s %d", agent::kPropertyNames[b], props[b]);
  for (int b = 0; b < agent::kNumContainment; ++b)
    std::printf(" %s %d", agent::kContainmentNames[b], contain[b]);
  std::printf("\n");
  std::printf("wrote %s (layout %d, hash %016llx) in %.1f s\n", o.out.c_str(), ds.layout,
              static_cast<unsigned long long>(agent::hash_dataset(ds)), sec);
}

}  // namespace

void add_dataset_command(CLI::App& app) {
  auto o = std::make_shared<DatasetOptions>();
  CLI::App* sub = app.add_subcommand("dataset", "Build the interaction dataset of the probe");
  sub->add_option("--out", o->out, "Output file (written to FILE.tmp, then renamed)")
      ->required()
      ->check(non_empty());
  sub->add_option("--seed", o->seed, "Seed of kitchens and random play");
  sub->add_option("--random-samples", o->random_samples,
                  "Random-play interaction samples (paper: 4000)")
      ->check(integer(0, kMaxDatasetItems));
  sub->add_option("--max-sequences", o->max_sequences, "Cap on scripted sequences (-1: all)")
      ->check(integer(-1, kMaxDatasetItems));
  sub->add_option("--stride", o->stride, "Run every N-th manifestation per kitchen (smoke runs)")
      ->check(integer(1, kMaxDatasetItems));
  sub->add_option("--kitchens", o->kitchens, "Use the first N task kitchens (1..8)")
      ->check(integer(1, 8));
  sub->add_option("--patch", o->patch, "Object patch side (32 or 64)")->check(one_of({32, 64}));
  sub->add_flag("--no-scripted", o->no_scripted, "Random play only");
  add_layout_option(sub, &o->layout);
  sub->callback([o] { run_dataset(*o); });
}

}  // namespace cli
