// COBRA-style object-model baseline (paper appendix): per-patch beta-VAE reconstruction
// with KL to a unit Gaussian, plus prediction of the next patch through the same decoder.
//
//   nets::CobraHead cobra(dqn, nets::CobraConfig{}, seed);
//   nets::forward(dqn, batch_t);                                  // z = Gaussian mean
//   nets::encode_objects(dqn, next_objects, mask_t1, B, z_next);  // for the next-step match
//   float l = nets::cobra_loss(cobra, in, beta_cobra, dz, &parts); // head grads +=
//   nets::ExtraGrads extra{dz, nullptr};  nets::backward(dqn, dq_int, dq_nav, &extra);
//
// Choices (docs/nets.md): the DQN's object code is the mean; a Linear(d_o -> d_o) head on it
// gives the log-variance. f_recon = Linear(d_o -> s0*s0*C0)-LR-[up2x, Conv3x3]-LR-[up2x,
// Conv3x3]-LR-[up2x, Conv3x3 -> 1], s0 = patch / 8 (the table's stride-2 transposed convs,
// written as nearest upsampling + 3x3 convs). f_cobramodel = MLP([z_sample, z_a] -> hidden
// -> d_o) with z_a the multiplicative action code of eq. 7; its target is the next-step
// patch whose encoding is most cosine-similar to z_t^i. Losses are means over objects of
// per-patch sums of squared errors; the reparameterization noise comes from the head's Rng.
#pragma once

#include <cstdint>

#include "arena/arena.h"
#include "engine/rng.h"
#include "nets/layers.h"
#include "nets/models.h"
#include "nets/params.h"

namespace nets {

struct CobraConfig {
  float beta_kl = 26.0f;          // hyperparameter table: KL coefficient
  int c0 = 64, c1 = 64, c2 = 32;  // decoder channels (table: Conv(64)-Conv(64)-Conv(32))
  int d_a = 64, hidden = 256;
};

struct Decoder {
  Linear fc;
  Conv2d conv[3];
  int s0 = 0, c0 = 0, patch = 0;
};

class CobraHead {
 public:
  CobraHead(const Model& dqn, const CobraConfig& cfg, std::uint64_t seed);
  CobraHead(const CobraHead&) = delete;
  CobraHead& operator=(const CobraHead&) = delete;

  CobraConfig cfg;
  int d_o = 0, n_objects = 0, max_batch = 0, n_actions = 0, patch = 0;
  Params params;
  arena::Arena scratch;
  engine::Rng rng;
  Linear logvar, w_o, w_b, pred[2];
  Decoder dec;
  ThreadPool* pool = nullptr;  // as Model::pool: not owned, the same bits for any threads
};

struct CobraBatch {
  const float* z = nullptr;             // [B, N, d_o] z_objects(dqn) (means)
  const float* mask = nullptr;          // [B, N]
  const float* patches = nullptr;       // [B, N, P, P]
  const int* chosen = nullptr;          // [B], -1: navigation (no prediction row)
  const int* action = nullptr;          // [B]
  const float* z_next = nullptr;        // [B, N, d_o]
  const float* mask_next = nullptr;     // [B, N]
  const float* patches_next = nullptr;  // [B, N, P, P]
  int B = 0;
};

struct CobraLosses {
  double recon = 0, kl = 0, pred = 0;
};

// Returns recon + beta_kl * kl + pred (unscaled); gradients are multiplied by `scale`.
// dz [B, N, d_o] is written.
double cobra_loss(CobraHead& h, const CobraBatch& in, float scale, float* dz,
                  CobraLosses* parts = nullptr);

}  // namespace nets
