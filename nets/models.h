// Attentive Object-DQN (the paper's section 4 and appendix architecture table) and its
// ablations, over one parameter arena and one scratch arena per model.
//
//   nets::ModelConfig cfg = nets::paper_config();     // or compact_config()
//   cfg.variant = nets::Variant::kAttention;          // aodqn / load; kNoAttention = dqn;
//                                                     // kMeanPool = dqn-avg
//   cfg.objects = nets::ObjectInput::kPixels;         // or kOracle / kOracleCategory
//   nets::Model model(cfg, /*seed=*/1);               // all memory is allocated here
//   nets::Batch in{ego, loc, patches, oracle, mask, B};
//   nets::QOut q = nets::forward(model, in);          // q.q_int [B,N,8], q.q_nav [B,8]
//   nets::zero_grad(model.params);
//   nets::backward(model, dq_int, dq_nav);            // grads into model.params.g
//   nets::clip_grad_norm(model.params, 0.076f);  nets::adam_step(model.params, adam, acfg);
//   model.pool = &pool;                               // optional nets::ThreadPool: same bits
//
// Shapes (row-major, N = cfg.max_objects, P = cfg.patch):
//   ego [B, E, E] grayscale in [0,1];  loc [B, L];  patches [B, N, P, P];
//   oracle [B, N, F] (only for the oracle inputs);  mask [B, N] (1 = object present);
//   E = cfg.ego_size, L = cfg.loc_in, F = cfg.oracle_features.
// Every call uses the fixed shape [B <= max_batch, N]. Absent objects are not encoded
// (their z is 0), never attended to, and their rows of dq_int are ignored by backward;
// the Q_int head runs only on row ranges that cover the present objects, so an absent
// object's Q_int row is 0 or a meaningless value (when it shares a range with present ones).
// The outputs and the activations ("tape") stay valid until the next forward() on this
// model. Aux heads read the tape through z_objects()/attention_objects() and hand their
// gradients back through ExtraGrads.
#pragma once

#include <cstdint>

#include "arena/arena.h"
#include "arena/fixed_vector.h"
#include "nets/layers.h"
#include "nets/params.h"

namespace nets {

// Paper: up to 20 detected objects per frame; batch 50 (appendix table). Past them forward
// throws arena::CapacityError-like std::invalid_argument naming the limit.
inline constexpr int kMaxObjectsDefault = 20;
inline constexpr int kMaxBatchDefault = 50;
// Convolutions per encoder: the paper's encoders have 3.
inline constexpr std::size_t kMaxConvs = 4;

enum class Variant { kAttention, kNoAttention, kMeanPool };
enum class ObjectInput { kPixels, kOracle, kOracleCategory };

struct ConvSpec {
  int out, k, stride, pad;
};

struct EncoderSpec {
  arena::FixedVector<ConvSpec, kMaxConvs> convs;
  int fc_out = 512;
};

struct ModelConfig {
  const char* preset = "paper";
  Variant variant = Variant::kAttention;
  ObjectInput objects = ObjectInput::kPixels;
  int max_batch = kMaxBatchDefault;
  int max_objects = kMaxObjectsDefault;
  // The observation's shape. The defaults are the kitchen's (kitchen/observation_contract.h);
  // agent/ sets these fields from there (agent::net_config) and agent::Learner refuses a
  // configuration that disagrees, so nets/ itself never includes kitchen/.
  int ego_size = 84;           // ego frame side (84x84 grayscale)
  int loc_in = 6;              // location floats
  int oracle_features = 14;    // ground-truth features per object; feature 0 is the category
  int oracle_categories = 32;  // one-hot width the category index is encoded over
  int patch = 32;              // object patch side (32, or 64)
  EncoderSpec ego, obj;
  int loc_hidden = 256, loc_out = 256;  // f_enc^loc MLP(loc_in-256-256)
  int oracle_hidden = 256;              // oracle encoder MLP(encoded-256-d_o)
  int q_hidden = 256;                   // Q heads: two hidden layers
  int n_int = 8, n_nav = 8;             // interaction / navigation actions
  int d_k = 64;                         // attention key/query width
};

ModelConfig paper_config();    // the appendix table (see docs/nets.md for the reading)
ModelConfig compact_config();  // ~10x fewer FLOPs per update (measured in docs/nets.md)
// "paper" | "compact" -> config; unknown name throws std::invalid_argument.
ModelConfig config_by_name(const char* preset);

// The oracle encoder's input width: the category one-hot followed by the other features.
inline int oracle_encoded(const ModelConfig& c) {
  return c.oracle_categories + c.oracle_features - 1;
}

struct Batch {
  const float* ego = nullptr;
  const float* loc = nullptr;
  const float* patches = nullptr;
  const float* oracle = nullptr;
  const float* mask = nullptr;
  int B = 0;
};

struct QOut {
  const float* q_int = nullptr;  // [B, N, n_int]
  const float* q_nav = nullptr;  // [B, n_nav]
};

// Gradients from auxiliary heads w.r.t. the tape's object encodings and attention outputs.
struct ExtraGrads {
  const float* dz_objects = nullptr;  // [B, N, d_o]
  const float* dattention = nullptr;  // [B, N, d_o] (attention variant only)
};

struct Tape {
  int B = 0;
  const float* ego_in = nullptr;  // inputs as given (not copied)
  const float* loc_in = nullptr;
  const float* obj_in = nullptr;  // patches or (masked) oracle features
  const float* mask = nullptr;
  float* ego_act[kMaxConvs + 1] = {};  // post-activation conv outputs
  float* obj_act[kMaxConvs + 1] = {};  // conv (or oracle hidden) outputs
  float* z = nullptr;                  // Z [B*N, d_o], the object encodings (0 if absent)
  int* present = nullptr;              // rows of the present objects, ascending
  int n_present = 0;
  float* z_present = nullptr;  // [n_present, d_o] encoder output (gathered)
  float* z_ego = nullptr;      // [B, ego.fc_out]
  float* loc_act[2] = {};
  float* ctx = nullptr;     // [B, d_ctx]
  float* q1 = nullptr;      // [B*N, d_k]
  float* k1 = nullptr;      // [B*N, d_k]
  float* p1 = nullptr;      // [B, N, N]
  float* a1 = nullptr;      // [B, N, d_o]  attention (or mean, broadcast) per object
  float* q2 = nullptr;      // [B, d_k]
  float* k2 = nullptr;      // [B*N, d_k]
  float* p2 = nullptr;      // [B, 1, N]
  float* a2 = nullptr;      // [B, d_o]
  float* int_in = nullptr;  // [B*N, d_int_in]
  float* int_h[2] = {};     // [B*N, q_hidden]
  float* q_int = nullptr;   // [B*N, n_int]
  float* nav_in = nullptr;  // [B, d_nav_in]
  float* nav_h[2] = {};
  float* q_nav = nullptr;  // [B, n_nav]
};

class Model {
 public:
  Model(const ModelConfig& cfg, std::uint64_t seed);
  Model(const Model&) = delete;
  Model& operator=(const Model&) = delete;

  ModelConfig cfg;
  Params params;
  arena::Arena scratch;  // the tape of the last forward + backward temporaries

  // layers (n_* say how many are used)
  Conv2d ego_conv[kMaxConvs];
  Conv2d obj_conv[kMaxConvs];
  int n_ego_conv = 0, n_obj_conv = 0;
  Linear ego_fc, obj_fc, oracle_fc[2], loc_fc[2];
  Linear wq1, wk1, wq2, wk2;
  Linear q_int_fc[3], q_nav_fc[3];

  int d_o = 0, d_ctx = 0, d_int_in = 0, d_nav_in = 0, obj_in_floats = 0;
  Tape tape;
  // Threads for this model's products (not owned; nullptr = the calling thread). Results
  // do not depend on it (docs/nets.md "Threads"), so it is not part of the configuration.
  ThreadPool* pool = nullptr;
};

QOut forward(Model& m, const Batch& in);
void backward(Model& m, const float* dq_int, const float* dq_nav,
              const ExtraGrads* extra = nullptr);

// Encodes objects (patches or oracle features [B, N, ...]) without touching the tape, e.g.
// the next state's encodings that label the object-model loss. Writes z [B*N, d_o].
// Absent objects (mask 0; mask may be nullptr = all present) get z = 0 and cost nothing.
void encode_objects(Model& m, const float* objects, const float* mask, int B, float* z);

// Accessors to the tape for auxiliary heads.
inline const float* z_objects(const Model& m) {
  return m.tape.z;
}
inline const float* attention_objects(const Model& m) {
  return m.tape.a1;
}
inline const float* z_context(const Model& m) {
  return m.tape.ctx;
}

// Multiply-adds of one forward pass at batch B (for GFLOP/s reports); conv layers apart.
struct FlopCount {
  double forward = 0, update = 0;  // update = forward + backward (2x, minus pixel dx)
  double conv_forward = 0, conv_update = 0;
};
FlopCount count_flops(const Model& m, int B);

std::uint64_t hash_config(const ModelConfig& cfg);

}  // namespace nets
