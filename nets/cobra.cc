#include "nets/cobra.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>

#include "nets/losses.h"
#include "nets/upsampled_conv.h"

namespace nets {

namespace {

float* alloc(arena::Arena& a, std::size_t n) {
  return LK_ALLOC(a, float, n);
}

struct DecTape {
  float* h = nullptr;  // fc output (post LR), [n, s0, s0, c0]
  float* act[3] = {};  // conv outputs (post LR for the first two)
};

// Every conv upsamples its input 2x first (nets/upsampled_conv.h).
void dec_forward(const Params& p, const Decoder& d, const float* z, int n, DecTape& t,
                 arena::Arena& s, ThreadPool* pool) {
  t.h = alloc(s, static_cast<std::size_t>(n) * d.fc.out);
  forward(p, d.fc, z, n, t.h, Act::kLeaky, pool);
  const float* cur = t.h;
  for (int i = 0; i < 3; ++i) {
    const Conv2d& c = d.conv[i];
    t.act[i] = alloc(s, static_cast<std::size_t>(n) * out_size(c));
    forward_upsampled(p, c, cur, n, t.act[i], s, i < 2 ? Act::kLeaky : Act::kNone, pool);
    cur = t.act[i];
  }
}

// dout [n, P*P] -> dz [n, d_o] (written); decoder parameter gradients added.
void dec_backward(Params& p, const Decoder& d, const float* z, const DecTape& t, const float* dout,
                  int n, float* dz, arena::Arena& s, ThreadPool* pool) {
  arena::Mark mark(s);
  const float* g = dout;
  for (int i = 2; i >= 0; --i) {
    const Conv2d& c = d.conv[i];
    const float* in = i > 0 ? t.act[i - 1] : t.h;
    float* din = alloc(s, static_cast<std::size_t>(n) * in_size(c) / 4);
    backward_upsampled(p, c, in, g, n, din, s, pool);
    leaky_relu_backward(in, din, static_cast<std::int64_t>(n) * in_size(c) / 4);
    g = din;
  }
  backward(p, d.fc, z, g, n, dz, false, pool);
}

double dotf(const float* a, const float* b, int d) {
  double s = 0;
  for (int t = 0; t < d; ++t) s += static_cast<double>(a[t]) * b[t];
  return s;
}

}  // namespace

CobraHead::CobraHead(const Model& dqn, const CobraConfig& c, std::uint64_t seed) : cfg(c) {
  if (dqn.cfg.objects != ObjectInput::kPixels)
    throw std::invalid_argument("COBRA needs a pixel object encoder");
  d_o = dqn.d_o;
  n_objects = dqn.cfg.max_objects;
  max_batch = dqn.cfg.max_batch;
  n_actions = dqn.cfg.n_int;
  patch = dqn.cfg.patch;
  if (patch % 8 != 0)
    throw std::invalid_argument("COBRA decoder needs a patch side divisible by 8");
  logvar = make_linear(params, d_o, d_o, "cobra.logvar");
  w_o = make_linear(params, d_o, cfg.d_a, "cobra.w_o");
  w_b = make_linear(params, n_actions, cfg.d_a, "cobra.w_b");
  pred[0] = make_linear(params, d_o + cfg.d_a, cfg.hidden, "cobra.pred0");
  pred[1] = make_linear(params, cfg.hidden, d_o, "cobra.pred1");
  dec.s0 = patch / 8;
  dec.c0 = cfg.c0;
  dec.patch = patch;
  dec.fc = make_linear(params, d_o, dec.s0 * dec.s0 * cfg.c0, "cobra.dec.fc");
  const int ch[4] = {cfg.c0, cfg.c1, cfg.c2, 1};
  for (int i = 0; i < 3; ++i)
    dec.conv[i] = make_conv(params, ch[i], ch[i + 1], 3, 1, 1, dec.s0 << (i + 1), dec.s0 << (i + 1),
                            "cobra.dec.conv");
  for (const Conv2d& cv : dec.conv) check_upsampled(cv);
  finalize(params);
  engine::Rng init_rng = engine::Rng::from_seed(seed, 0x636f6272 /* "cobr" */);
  for (const Linear* l : {&logvar, &w_o, &w_b, &pred[0], &pred[1], &dec.fc})
    init(params, *l, init_rng);
  for (const Conv2d& cv : dec.conv) init(params, cv, init_rng);
  rng = engine::Rng::from_seed(seed, 0x6e6f697365 /* "noise" */);
  // two decoder tapes + their gradients at B*N rows, and one conv call's own scratch
  const std::size_t R = static_cast<std::size_t>(max_batch) * n_objects;
  std::size_t dec_floats = dec.fc.out, conv_floats = 0;
  for (const Conv2d& cv : dec.conv) {
    dec_floats += in_size(cv) / 4 + out_size(cv);
    conv_floats = std::max(conv_floats, upsampled_scratch_floats(cv, static_cast<int>(R)));
  }
  const std::size_t floats = R * (2 * dec_floats + 2 * dec_floats + 16 * d_o + 4 * cfg.d_a +
                                  2 * cfg.hidden + 2 * patch * patch) +
                             conv_floats + 64 * 64;
  scratch.init(floats * sizeof(float), "cobra scratch");
}

double cobra_loss(CobraHead& hd, const CobraBatch& in, float scale, float* dz, CobraLosses* parts) {
  const int B = in.B, N = hd.n_objects, d = hd.d_o, da = hd.cfg.d_a, PP = hd.patch * hd.patch;
  if (B < 1 || B > hd.max_batch) throw std::invalid_argument("cobra: batch out of range");
  std::memset(dz, 0, sizeof(float) * B * N * d);
  arena::Arena& s = hd.scratch;
  arena::Mark mark(s);
  Params& p = hd.params;

  // present objects at t
  int* obj = LK_ALLOC(s, int, static_cast<std::size_t>(B) * N);
  int R = 0;
  for (int r = 0; r < B * N; ++r)
    if (in.mask[r] != 0.0f) obj[R++] = r;
  CobraLosses L;
  if (R == 0) {
    if (parts) *parts = L;
    return 0.0f;
  }
  float* mu = alloc(s, static_cast<std::size_t>(R) * d);
  float* target = alloc(s, static_cast<std::size_t>(R) * PP);
  for (int r = 0; r < R; ++r) {
    std::memcpy(mu + r * d, in.z + static_cast<std::size_t>(obj[r]) * d, sizeof(float) * d);
    std::memcpy(target + static_cast<std::size_t>(r) * PP,
                in.patches + static_cast<std::size_t>(obj[r]) * PP, sizeof(float) * PP);
  }
  float* lv = alloc(s, static_cast<std::size_t>(R) * d);
  forward(p, hd.logvar, mu, R, lv, Act::kNone, hd.pool);
  float* eps = alloc(s, static_cast<std::size_t>(R) * d);
  float* zs = alloc(s, static_cast<std::size_t>(R) * d);
  reparameterize(mu, lv, static_cast<std::int64_t>(R) * d, hd.rng, eps, zs);

  // reconstruction: mean over objects of the per-patch squared error
  DecTape rt;
  dec_forward(p, hd.dec, zs, R, rt, s, hd.pool);
  float* drec = alloc(s, static_cast<std::size_t>(R) * PP);
  L.recon = mse(rt.act[2], target, static_cast<std::int64_t>(R) * PP, drec, scale * PP) * PP;

  // prediction rows: present objects of interaction samples
  float* dzs = LK_ALLOC_ZEROED(s, float, static_cast<std::size_t>(R) * d);
  int* prow = LK_ALLOC(s, int, R);  // index into the R rows
  int* psample = LK_ALLOC(s, int, R);
  float* ptarget = alloc(s, static_cast<std::size_t>(R) * PP);
  int* sample_of = LK_ALLOC(s, int, B);
  int nb = 0, Rp = 0;
  for (int b = 0; b < B; ++b) {
    const int c = in.chosen[b];
    sample_of[b] = (c >= 0 && c < N && in.mask[b * N + c] != 0.0f) ? nb++ : -1;
    if (sample_of[b] >= 0 && (in.action[b] < 0 || in.action[b] >= hd.n_actions))
      throw std::invalid_argument("cobra: interaction index out of range");
  }
  for (int r = 0; r < R; ++r) {
    const int b = obj[r] / N;
    if (sample_of[b] < 0) continue;
    const float* zi = in.z + static_cast<std::size_t>(obj[r]) * d;
    int best = -1;
    double best_cos = -INFINITY;
    for (int j = 0; j < N; ++j) {
      if (in.mask_next[b * N + j] == 0.0f) continue;
      const float* zj = in.z_next + (static_cast<std::size_t>(b) * N + j) * d;
      const double c = dotf(zi, zj, d) / (std::sqrt(dotf(zi, zi, d) * dotf(zj, zj, d)) + 1e-12);
      if (c > best_cos) {
        best_cos = c;
        best = j;
      }
    }
    if (best < 0) continue;
    prow[Rp] = r;
    psample[Rp] = sample_of[b];
    std::memcpy(ptarget + static_cast<std::size_t>(Rp) * PP,
                in.patches_next + (static_cast<std::size_t>(b) * N + best) * PP,
                sizeof(float) * PP);
    ++Rp;
  }
  if (Rp > 0) {
    float* zc = alloc(s, static_cast<std::size_t>(nb) * d);
    float* onehot = LK_ALLOC_ZEROED(s, float, static_cast<std::size_t>(nb) * hd.n_actions);
    for (int b = 0; b < B; ++b) {
      if (sample_of[b] < 0) continue;
      std::memcpy(zc + sample_of[b] * d,
                  in.z + (static_cast<std::size_t>(b) * N + in.chosen[b]) * d, sizeof(float) * d);
      onehot[sample_of[b] * hd.n_actions + in.action[b]] = 1.0f;
    }
    float* u = alloc(s, static_cast<std::size_t>(nb) * da);
    float* v = alloc(s, static_cast<std::size_t>(nb) * da);
    float* za = alloc(s, static_cast<std::size_t>(nb) * da);
    forward(p, hd.w_o, zc, nb, u, Act::kNone, hd.pool);
    forward(p, hd.w_b, onehot, nb, v, Act::kNone, hd.pool);
    hadamard(u, v, static_cast<std::int64_t>(nb) * da, za);
    const int xin = d + da;
    float* x = alloc(s, static_cast<std::size_t>(Rp) * xin);
    for (int k = 0; k < Rp; ++k) {
      std::memcpy(x + k * xin, zs + static_cast<std::size_t>(prow[k]) * d, sizeof(float) * d);
      std::memcpy(x + k * xin + d, za + psample[k] * da, sizeof(float) * da);
    }
    float* h = alloc(s, static_cast<std::size_t>(Rp) * hd.cfg.hidden);
    float* zp = alloc(s, static_cast<std::size_t>(Rp) * d);
    forward(p, hd.pred[0], x, Rp, h, Act::kLeaky, hd.pool);
    forward(p, hd.pred[1], h, Rp, zp, Act::kNone, hd.pool);
    DecTape pt;
    dec_forward(p, hd.dec, zp, Rp, pt, s, hd.pool);
    float* dpred = alloc(s, static_cast<std::size_t>(Rp) * PP);
    L.pred = mse(pt.act[2], ptarget, static_cast<std::int64_t>(Rp) * PP, dpred, scale * PP) * PP;
    // backward of the prediction branch
    float* dzp = alloc(s, static_cast<std::size_t>(Rp) * d);
    dec_backward(p, hd.dec, zp, pt, dpred, Rp, dzp, s, hd.pool);
    float* dh = alloc(s, static_cast<std::size_t>(Rp) * hd.cfg.hidden);
    backward(p, hd.pred[1], h, dzp, Rp, dh, false, hd.pool);
    leaky_relu_backward(h, dh, static_cast<std::int64_t>(Rp) * hd.cfg.hidden);
    float* dx = alloc(s, static_cast<std::size_t>(Rp) * xin);
    backward(p, hd.pred[0], x, dh, Rp, dx, false, hd.pool);
    float* dza = LK_ALLOC_ZEROED(s, float, static_cast<std::size_t>(nb) * da);
    for (int k = 0; k < Rp; ++k) {
      float* g = dzs + static_cast<std::size_t>(prow[k]) * d;
      for (int t = 0; t < d; ++t) g[t] += dx[k * xin + t];
      for (int t = 0; t < da; ++t) dza[psample[k] * da + t] += dx[k * xin + d + t];
    }
    float* du = LK_ALLOC_ZEROED(s, float, static_cast<std::size_t>(nb) * da);
    float* dv = LK_ALLOC_ZEROED(s, float, static_cast<std::size_t>(nb) * da);
    hadamard_backward(u, v, dza, static_cast<std::int64_t>(nb) * da, du, dv);
    float* dzc = alloc(s, static_cast<std::size_t>(nb) * d);
    backward(p, hd.w_o, zc, du, nb, dzc, false, hd.pool);
    backward(p, hd.w_b, onehot, dv, nb, nullptr, false, hd.pool);
    for (int b = 0; b < B; ++b) {
      if (sample_of[b] < 0) continue;
      float* g = dz + (static_cast<std::size_t>(b) * N + in.chosen[b]) * d;
      for (int t = 0; t < d; ++t) g[t] += dzc[sample_of[b] * d + t];
    }
  }

  // backward of the reconstruction, the reparameterization and the KL
  {
    float* dzr = alloc(s, static_cast<std::size_t>(R) * d);
    dec_backward(p, hd.dec, zs, rt, drec, R, dzr, s, hd.pool);
    for (std::size_t i = 0; i < static_cast<std::size_t>(R) * d; ++i) dzs[i] += dzr[i];
  }
  float* dmu = LK_ALLOC_ZEROED(s, float, static_cast<std::size_t>(R) * d);
  float* dlv = LK_ALLOC_ZEROED(s, float, static_cast<std::size_t>(R) * d);
  reparameterize_backward(lv, eps, dzs, static_cast<std::int64_t>(R) * d, dmu, dlv);
  L.kl = kl_unit_gaussian(mu, lv, static_cast<std::int64_t>(R) * d, dmu, dlv,
                          scale * hd.cfg.beta_kl / R) /
         R;
  backward(p, hd.logvar, mu, dlv, R, dmu, true, hd.pool);
  for (int r = 0; r < R; ++r) {
    float* g = dz + static_cast<std::size_t>(obj[r]) * d;
    for (int t = 0; t < d; ++t) g[t] += dmu[r * d + t];
  }
  if (parts) *parts = L;
  return L.recon + hd.cfg.beta_kl * L.kl + L.pred;
}

}  // namespace nets
