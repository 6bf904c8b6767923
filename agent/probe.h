// The representation probe (paper section 5.2, Table 2): a frozen object encoder, one linear
// layer per feature set, mean average precision on held-out objects.
//
//   agent::Dataset ds = agent::load_dataset("runs/interactions.lkds");
//   nets::Model& enc = learner.online;                 // any nets::Model with pixel input
//   agent::ProbeConfig pc;  pc.seed = 1;               // pc.epochs = 2000 (the paper)
//   agent::ProbeResult r = agent::run_probe(enc, ds, pc);
//   r.sets[agent::kCategory].test.map;  .se;  .columns  // mAP over classes, s.e. over classes
//   std::puts(agent::probe_table({r}, {"load"}).c_str());  // and probe_json(...)
//
// Steps (docs/probe.md "Probe"): every object patch of the dataset is encoded once with
// nets::encode_objects (pixels / 255, as the learner stages them) -- the encoder is frozen,
// so its codes z are constants; frames (not objects: objects of one frame share a view) are
// split 80/20 by a seeded shuffle; z is standardized with the training split's per-dimension
// mean and s.d.; then each feature set trains one nets::Linear (d_o -> classes) full-batch
// with Adam (lr 1e-3, PyTorch's default) for `epochs` epochs: softmax cross-entropy for
// Category (one class per ObjectType), mean sigmoid cross-entropy for the 6 properties and
// the 2 containment relations. Test scores are log-softmax (Category) and logits (binary);
// AP per column as sklearn (agent/average_precision.h); columns without a positive test
// object are left out of the mean. Deterministic from (encoder, dataset, seed).
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "agent/average_precision.h"
#include "agent/dataset.h"
#include "agent/learner.h"
#include "engine/rng.h"
#include "nets/layers.h"
#include "nets/models.h"
#include "nets/params.h"

namespace agent {

enum FeatureSet { kCategory = 0, kProperties = 1, kContainment = 2 };
inline constexpr int kNumFeatureSets = 3;
const char* feature_set_name(int set);  // "Category", "Object-Properties", "Containment"
int feature_set_columns(int set);       // 31, 6, 2

struct ProbeConfig {
  std::uint64_t seed = 1;       // split and linear-layer init
  int epochs = 2000;            // paper appendix: 2000 epochs
  float lr = 1e-3f;             // Adam (paper silent; PyTorch's default)
  float train_fraction = 0.8f;  // paper appendix: 80/20 split
};

struct FeatureSetResult {
  MeanAp test;                    // over the columns with a positive test object
  std::vector<double> per_class;  // test AP per column, -1 for a skipped column
  double final_loss = 0;          // training loss after the last epoch
};

struct ProbeResult {
  FeatureSetResult sets[kNumFeatureSets];
  int train_objects = 0, test_objects = 0, d_o = 0, epochs = 0;
  double encode_seconds = 0, train_seconds = 0;
};

// One linear layer trained full-batch on fixed inputs; all memory sized at init.
struct LinearProbe {
  int set = 0, rows = 0, in = 0, out = 0;
  nets::Params params;
  nets::Linear fc;
  nets::AdamState adam;
  nets::AdamConfig adam_cfg;
  std::vector<float> logits, dlogits;  // [rows, out]
  std::vector<float> target;           // [rows, out] one-hot / 0-1 labels
};
// x is not copied: it must outlive the probe. Labels from objects[index[r]] for row r.
void probe_init(LinearProbe& p, int set, int rows, int in, const ProbeConfig& c, engine::Rng& rng,
                const std::vector<ObjectSample>& objects, const std::vector<int>& index);
// One full-batch epoch on x [rows, in]: forward, loss, backward, Adam. Returns the loss
// before the update. Makes no heap allocation.
double probe_epoch(LinearProbe& p, const float* x);
// Scores of x [rows, in] for AP: log-softmax (Category) or logits (binary); [rows, out].
void probe_scores(LinearProbe& p, const float* x, int rows, float* scores);

// Labels of one feature set as a 0/1 matrix [objects in index, columns].
std::vector<std::uint8_t> label_matrix(int set, const std::vector<ObjectSample>& objects,
                                       const std::vector<int>& index);

// Encodes every object of ds with the frozen encoder: z [objects, d_o].
std::vector<float> encode_dataset(nets::Model& encoder, const Dataset& ds);
// Frames shuffled with seed, the first train_fraction of them train; returns object indices.
void split_objects(const Dataset& ds, std::uint64_t seed, float train_fraction,
                   std::vector<int>* train, std::vector<int>* test);

// Throws std::invalid_argument for an empty split, bad config or a non-pixel encoder.
ProbeResult run_probe(nets::Model& encoder, const Dataset& ds, const ProbeConfig& c);
// Same on precomputed codes z [objects, d] (tests; other encoders).
ProbeResult run_probe_on_codes(const std::vector<float>& z, int d, const Dataset& ds,
                               const ProbeConfig& c);

// The online network of a run checkpoint (agent/train.h's checkpoint.bin), for probing.
// The run header is read as agent/train.cc's read_header reads it (a copy until train.h
// exposes a loader; a layout change fails loudly on the magic, version or checksum).
// agent_slug / task get the run's agent and task. Throws agent::FormatError (one line).
struct LoadedEncoder {
  std::unique_ptr<Learner> learner;  // learner->online is the encoder
  std::string agent, task, preset;
  int layout = kitchen::kFirstLayout;  // the kitchen layout it was trained in
};
LoadedEncoder load_checkpoint_encoder(const std::string& path);

// A table (one row per encoder, mAP ± s.e. per feature set) and its JSON form.
std::string probe_table(const std::vector<ProbeResult>& results,
                        const std::vector<std::string>& names);
std::string probe_json(const std::vector<ProbeResult>& results,
                       const std::vector<std::string>& names);

}  // namespace agent
