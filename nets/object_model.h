// Auxiliary heads on the Attentive Object-DQN: the LOAD Attentive Object-Model (paper
// eqs. 4-7) and the OCN contrastive loss; both hand gradients back to the DQN's encoder.
//
//   nets::ObjectModel om(dqn, nets::ObjectModelConfig{}, seed);
//   nets::forward(dqn, batch_t);                              // tape holds Z_t, A(Z_t)
//   nets::encode_objects(dqn, patches_t1, mask_t1, B, z_next); // labels (detached)
//   nets::zero_grad(om.params);
//   float l = nets::object_model_loss(om, in, beta_model, dz, dattn);   // head grads +=
//   nets::ExtraGrads extra{dz, dattn};
//   nets::backward(dqn, dq_int, dq_nav, &extra);
//   nets::Params* sets[2] = {&dqn.params, &om.params};
//   nets::clip_grad_norm(sets, 2, 0.076f);                     // joint norm, as PyTorch
//
// Choices (docs/nets.md): the next-step encodings that serve as positive and negative
// labels are constants (no gradient flows into them); the K negatives are drawn uniformly,
// with replacement, from all present next-step objects of the batch other than the
// positive, using the head's own engine::Rng; only interaction steps (chosen >= 0) give
// model rows; the logit cap is softmax_xent's hard clamp.
#pragma once

#include <cstdint>

#include "arena/arena.h"
#include "engine/rng.h"
#include "nets/layers.h"
#include "nets/losses.h"
#include "nets/models.h"
#include "nets/params.h"

namespace nets {

struct ObjectModelConfig {
  bool attention = true;              // f_model([z, A(z, Z), z_a]); false: f_model([z, z_a])
  int d_a = 64;                       // table: W^o MLP(512-64), W^b MLP(8-64)
  int hidden = 256;                   // table: f_model MLP(1088-256)-AF-MLP(256-512)
  int negatives = 20;                 // hyperparameter table: number of negative examples
  float temperature = 8.75e-5f;       // hyperparameter table: temperature tau
  float cap = kLogitCapDefault;       // hyperparameter table: upper bound m = 85
  CapMode cap_mode = CapMode::kSoft;  // how m bounds a logit (nets/losses.h, docs/nets.md)
  static constexpr float kLogitCapDefault = 85.0f;
};

class ObjectModel {
 public:
  ObjectModel(const Model& dqn, const ObjectModelConfig& cfg, std::uint64_t seed);
  ObjectModel(const ObjectModel&) = delete;
  ObjectModel& operator=(const ObjectModel&) = delete;

  ObjectModelConfig cfg;
  int d_o = 0, n_objects = 0, max_batch = 0, n_actions = 0;
  Params params;
  arena::Arena scratch;
  engine::Rng rng;  // negative sampling
  Linear w_o, w_b, fc[2];
  // diagnostics of the last object_model_loss: share of its logits above the cap
  double capped_fraction = 0;
  ThreadPool* pool = nullptr;  // as Model::pool: not owned, the same bits for any threads
};

struct ObjectModelBatch {
  const float* z = nullptr;          // [B, N, d_o]  z_objects(dqn)
  const float* attn = nullptr;       // [B, N, d_o]  attention_objects(dqn) (attention only)
  const float* mask = nullptr;       // [B, N]
  const int* chosen = nullptr;       // [B] object index of the interaction, -1: navigation
  const int* action = nullptr;       // [B] interaction index in [0, n_int)
  const float* z_next = nullptr;     // [B, N, d_o]  encode_objects(dqn, next patches)
  const float* mask_next = nullptr;  // [B, N]
  int B = 0;
};

// Mean over model rows of -log p(z+ | ...) (eq. 5), times `scale` (beta_model). Adds head
// parameter gradients into om.params.g; writes dz and dattn ([B, N, d_o], may be the same
// size as the tape's; dattn may be nullptr without attention). Returns the unscaled loss
// (0 when no row qualifies).
double object_model_loss(ObjectModel& om, const ObjectModelBatch& in, float scale, float* dz,
                         float* dattn);

// What the model predicts for one frame (no gradient, no rng draw; `loadkit view`):
// D_i = f_model([z_i, A_i, z_a]) for every present object i, z_a coding the interaction
// `action` on object `chosen` (eqs. 6-7). z, attn: [N, d_o] of the frame (attn unused
// without attention), mask [N]; writes pred [N, d_o] (absent rows 0). Throws
// std::invalid_argument when `chosen` is absent or `action` out of range.
void object_model_predict(ObjectModel& om, const float* z, const float* attn, const float* mask,
                          int chosen, int action, float* pred);
// Eq. 4's label of an object encoding zi [d]: the index of the present next-step encoding
// (z_next [N, d], mask_next [N]) with the highest cosine similarity (lowest index on ties),
// -1 when none is present.
int next_step_label(const float* zi, const float* z_next, const float* mask_next, int N, int d);

// Softmax contrastive loss over candidate sets, candidate 0 the positive:
//   loss = mean_r xent(cap_mode(pred_r . cand_{r,k} / tau, cap), target 0)
// pred [R, d], cands [R, K1, d]. dpred (written, scaled) may be nullptr.
// `capped`, when non-null, receives the number of raw logits x = s / tau on the cap's flat
// part: x > cap with CapMode::kHard (they pass no gradient), |x| > cap with kSoft (tanh
// saturates on both sides): a diagnostic of how much of the loss the cap flattens.
double contrastive_loss(const float* pred, const float* cands, int R, int K1, int d, float tau,
                        float cap, float scale, float* dpred, long* capped = nullptr,
                        CapMode mode = CapMode::kSoft);

// OCN (appendix, n-tuplet softmax with temperature): anchor z_t^i, positive the present
// next-step encoding of the same state nearest in L2, negatives the other present ones.
// Rows with fewer than two present next-step objects are skipped. Mean over rows, dz
// ([B, N, d_o], written, scaled) receives the anchor gradients; next-step encodings are
// constants.
double ocn_loss(const float* z, const float* mask, const float* z_next, const float* mask_next,
                int B, int N, int d, float tau, float cap, float scale, float* dz,
                arena::Arena& scratch, CapMode mode = CapMode::kSoft);

}  // namespace nets
