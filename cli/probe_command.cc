// `loadkit probe`: the linear probe of frozen object encoders (agent/probe.h), Table 2.
//
//   loadkit probe --dataset runs/interactions.lkds --random-init compact --init-seed 1
//   loadkit probe --dataset runs/interactions.lkds --checkpoint runs/load/checkpoint.bin --json
//
// One row per encoder (mAP ± s.e. over classes), plus a mean ± s.e. row over encoders when
// there are several (the paper's Table 2 averages over the 8 tasks' encoders).
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "agent/agents.h"
#include "agent/dataset.h"
#include "agent/probe.h"
#include "agent/serialize.h"
#include "agent/train_config.h"
#include "cli/commands.h"
#include "nets/models.h"

namespace cli {

namespace {

struct ProbeOptions {
  std::string dataset;
  std::vector<std::string> checkpoints;
  std::vector<std::string> random_init;  // presets of freshly initialised encoders
  std::uint64_t init_seed = 1;
  std::uint64_t seed = 1;
  int epochs = 2000;
  float lr = 1e-3f;
  bool json = false;
  std::string out;
};

void run_probe_command(const ProbeOptions& o) {
  if (o.checkpoints.empty() && o.random_init.empty())
    throw Error("give at least one encoder: --checkpoint FILE or --random-init PRESET");
  agent::Dataset ds = agent::load_dataset(o.dataset);
  agent::ProbeConfig pc;
  pc.seed = o.seed;
  pc.epochs = o.epochs;
  pc.lr = o.lr;
  std::vector<agent::ProbeResult> results;
  std::vector<std::string> names;
  for (const std::string& path : o.checkpoints) {
    agent::LoadedEncoder enc = agent::load_checkpoint_encoder(path);
    // an encoder is probed on patches of the kitchen it learned in (docs/probe.md)
    if (enc.layout != ds.layout)
      throw Error(path + ": trained in kitchen layout " + std::to_string(enc.layout) +
                  ", the dataset was built in layout " + std::to_string(ds.layout) +
                  " (build one with loadkit dataset --layout " + std::to_string(enc.layout) + ")");
    try {
      results.push_back(agent::run_probe(enc.learner->online, ds, pc));
    } catch (const std::invalid_argument& e) {
      throw Error(path + ": " + e.what());
    }
    names.push_back(enc.agent + " " + enc.task + " (" + path + ")");
  }
  for (const std::string& preset : o.random_init) {
    nets::ModelConfig cfg;
    try {
      cfg = agent::with_observation_contract(nets::config_by_name(preset.c_str()));
    } catch (const std::invalid_argument& e) {
      throw Error("--random-init: unknown preset '" + preset + "' (expected paper|compact)");
    }
    agent::AgentSpec spec;
    agent::parse_agent("load", &spec);
    agent::apply(spec, cfg);
    cfg.patch = ds.patch_size;
    auto model = std::make_unique<nets::Model>(cfg, o.init_seed);
    try {
      results.push_back(agent::run_probe(*model, ds, pc));
    } catch (const std::invalid_argument& e) {
      throw Error(e.what());
    }
    names.push_back("random-init " + preset + " seed " + std::to_string(o.init_seed));
  }
  const std::string json = agent::probe_json(results, names);
  if (!o.out.empty()) agent::write_file_atomic(o.out, json);
  if (o.json) {
    std::fputs(json.c_str(), stdout);
  } else {
    const agent::DatasetCounts k = agent::counts(ds);
    std::printf(
        "dataset %s (layout %d): %d objects in %d frames; split %d train / %d test objects; "
        "%d epochs\n",
        o.dataset.c_str(), ds.layout, k.objects, k.frames, results[0].train_objects,
        results[0].test_objects, o.epochs);
    std::fputs(agent::probe_table(results, names).c_str(), stdout);
    for (std::size_t i = 0; i < results.size(); ++i)
      std::printf("%s: encode %.1f s, train %.1f s\n", names[i].c_str(), results[i].encode_seconds,
                  results[i].train_seconds);
  }
}

}  // namespace

void add_probe_command(CLI::App& app) {
  auto o = std::make_shared<ProbeOptions>();
  CLI::App* sub = app.add_subcommand("probe", "Linear probe of frozen object encoders (Table 2)");
  sub->add_option("--dataset", o->dataset, "Interaction dataset (loadkit dataset --out)")
      ->required();
  sub->add_option("--checkpoint", o->checkpoints, "Run checkpoint whose encoder to probe (repeat)");
  sub->add_option("--random-init", o->random_init,
                  "Probe a freshly initialised encoder of this preset (paper|compact; a floor)");
  sub->add_option("--init-seed", o->init_seed, "Seed of the --random-init encoders");
  sub->add_option("--seed", o->seed, "Seed of the split and the linear layers");
  sub->add_option("--epochs", o->epochs, "Full-batch epochs per linear layer (paper: 2000)")
      ->check(integer(0, kMaxCount));
  sub->add_option("--lr", o->lr, "Adam learning rate of the linear layers")
      ->check(real(0, 1, Open::Low));
  sub->add_flag("--json", o->json, "Print JSON instead of the table");
  sub->add_option("--out", o->out, "Also write the JSON to this file (atomically)")
      ->check(non_empty());
  sub->callback([o] { run_probe_command(*o); });
}

}  // namespace cli
