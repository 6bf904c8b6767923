#include "nets/object_model.h"

#include <cmath>
#include <cstring>
#include <stdexcept>

#include "nets/losses.h"

namespace nets {

namespace {
float* alloc(arena::Arena& a, std::size_t n) {
  return LK_ALLOC(a, float, n);
}
double dotf(const float* a, const float* b, int d) {
  double s = 0;
  for (int t = 0; t < d; ++t) s += static_cast<double>(a[t]) * b[t];
  return s;
}
// z_a = W^o z_c (.) W^b onehot(b) (eq. 7) for nb rows; u, v: W^o z_c and W^b onehot(b).
void interaction_code(const ObjectModel& om, const float* zc, const float* onehot, int nb, float* u,
                      float* v, float* za) {
  forward(om.params, om.w_o, zc, nb, u, Act::kNone, om.pool);
  forward(om.params, om.w_b, onehot, nb, v, Act::kNone, om.pool);
  hadamard(u, v, static_cast<std::int64_t>(nb) * om.cfg.d_a, za);
}
// D = f_model(x) = fc1(LR(fc0(x))) (eq. 6) for R rows; h: the hidden activations.
void f_model(const ObjectModel& om, const float* x, int R, float* h, float* D) {
  forward(om.params, om.fc[0], x, R, h, Act::kLeaky, om.pool);
  forward(om.params, om.fc[1], h, R, D, Act::kNone, om.pool);
}
}  // namespace

int next_step_label(const float* zi, const float* z_next, const float* mask_next, int N, int d) {
  const double ni = std::sqrt(dotf(zi, zi, d));
  int best = -1;
  double best_cos = -INFINITY;
  for (int j = 0; j < N; ++j) {
    if (mask_next[j] == 0.0f) continue;
    const float* zj = z_next + static_cast<std::size_t>(j) * d;
    const double nj = std::sqrt(dotf(zj, zj, d));
    const double c = dotf(zi, zj, d) / (ni * nj + 1e-12);
    if (c > best_cos) {  // strict: ties keep the lowest index
      best_cos = c;
      best = j;
    }
  }
  return best;
}

ObjectModel::ObjectModel(const Model& dqn, const ObjectModelConfig& c, std::uint64_t seed)
    : cfg(c) {
  d_o = dqn.d_o;
  n_objects = dqn.cfg.max_objects;
  max_batch = dqn.cfg.max_batch;
  n_actions = dqn.cfg.n_int;
  if (cfg.attention && dqn.cfg.variant == Variant::kNoAttention)
    throw std::invalid_argument("object model with attention needs an attention DQN");
  w_o = make_linear(params, d_o, cfg.d_a, "om.w_o");
  w_b = make_linear(params, n_actions, cfg.d_a, "om.w_b");
  const int in = d_o + (cfg.attention ? d_o : 0) + cfg.d_a;
  fc[0] = make_linear(params, in, cfg.hidden, "om.fc0");
  fc[1] = make_linear(params, cfg.hidden, d_o, "om.fc1");
  finalize(params);
  engine::Rng init_rng = engine::Rng::from_seed(seed, 0x6f6d /* "om" */);
  init(params, w_o, init_rng);
  init(params, w_b, init_rng);
  init(params, fc[0], init_rng);
  init(params, fc[1], init_rng);
  rng = engine::Rng::from_seed(seed, 0x6e6567 /* "neg" */);
  // rows, inputs, hidden, predictions, candidates (K+1 per row) and their gradients
  const std::size_t R = static_cast<std::size_t>(max_batch) * n_objects;
  const std::size_t K1 = cfg.negatives + 1;
  const std::size_t floats =
      R * (2 * in + 2 * cfg.hidden + 2 * d_o + K1 * d_o + 2 * K1) +
      static_cast<std::size_t>(max_batch) * (8 * cfg.d_a + 2 * d_o + n_actions) + 2 * R + 64 * 64;
  scratch.init(floats * sizeof(float), "object model scratch");
}

double contrastive_loss(const float* pred, const float* cands, int R, int K1, int d, float tau,
                        float cap, float scale, float* dpred, long* capped, CapMode mode) {
  if (capped != nullptr) *capped = 0;
  if (R == 0) return 0.0f;
  double total = 0;
  float s[256], ds[256];
  if (K1 > 256) throw std::invalid_argument("contrastive_loss: more than 256 candidates");
  for (int r = 0; r < R; ++r) {
    const float* p = pred + static_cast<std::size_t>(r) * d;
    const float* c = cands + static_cast<std::size_t>(r) * K1 * d;
    for (int k = 0; k < K1; ++k) s[k] = static_cast<float>(dotf(p, c + k * d, d));
    if (capped != nullptr)
      for (int k = 0; k < K1; ++k) {
        // the hard cap flattens only the top; tanh flattens both sides
        const double x = static_cast<double>(s[k]) / tau;
        *capped += (mode == CapMode::kHard ? x : std::fabs(x)) > cap ? 1 : 0;
      }
    total += softmax_xent(s, K1, 0, tau, cap, dpred ? ds : nullptr, scale / R, mode);
    if (dpred != nullptr) {
      float* dp = dpred + static_cast<std::size_t>(r) * d;
      for (int t = 0; t < d; ++t) {
        double g = 0;
        for (int k = 0; k < K1; ++k) g += static_cast<double>(ds[k]) * c[k * d + t];
        dp[t] = static_cast<float>(g);
      }
    }
  }
  return total / R;
}

double object_model_loss(ObjectModel& om, const ObjectModelBatch& in, float scale, float* dz,
                         float* dattn) {
  const int B = in.B, N = om.n_objects, d = om.d_o, da = om.cfg.d_a;
  if (B < 1 || B > om.max_batch) throw std::invalid_argument("object model: batch out of range");
  const int K = om.cfg.negatives, K1 = K + 1;
  om.capped_fraction = 0;
  std::memset(dz, 0, sizeof(float) * B * N * d);
  if (dattn != nullptr) std::memset(dattn, 0, sizeof(float) * B * N * d);
  arena::Arena& s = om.scratch;
  arena::Mark mark(s);

  // pool of present next-step objects (negatives are drawn from it)
  int* pool = LK_ALLOC(s, int, static_cast<std::size_t>(B) * N);
  int npool = 0;
  for (int r = 0; r < B * N; ++r)
    if (in.mask_next[r] != 0.0f) pool[npool++] = r;

  // interaction samples: z_a = W^o z_c (.) W^b onehot(b)  (eq. 7)
  int* sample_of = LK_ALLOC(s, int, B);
  int nb = 0;
  for (int b = 0; b < B; ++b) {
    sample_of[b] = -1;
    const int c = in.chosen[b];
    if (c < 0 || c >= N || in.mask[b * N + c] == 0.0f) continue;
    if (in.action[b] < 0 || in.action[b] >= om.n_actions)
      throw std::invalid_argument("object model: interaction index out of range");
    sample_of[b] = nb++;
  }
  if (nb == 0 || npool < 2) return 0.0f;
  float* zc = alloc(s, static_cast<std::size_t>(nb) * d);
  float* onehot = LK_ALLOC_ZEROED(s, float, static_cast<std::size_t>(nb) * om.n_actions);
  for (int b = 0; b < B; ++b) {
    if (sample_of[b] < 0) continue;
    std::memcpy(zc + sample_of[b] * d, in.z + (static_cast<std::size_t>(b) * N + in.chosen[b]) * d,
                sizeof(float) * d);
    onehot[sample_of[b] * om.n_actions + in.action[b]] = 1.0f;
  }
  float* u = alloc(s, static_cast<std::size_t>(nb) * da);
  float* v = alloc(s, static_cast<std::size_t>(nb) * da);
  float* za = alloc(s, static_cast<std::size_t>(nb) * da);
  interaction_code(om, zc, onehot, nb, u, v, za);

  // model rows: present objects of interaction samples; label = next-step encoding of the
  // same state with the highest cosine similarity (eq. 4's argmax), K random negatives
  const int in_w = om.fc[0].in;
  float* x = alloc(s, static_cast<std::size_t>(B) * N * in_w);
  float* cands = alloc(s, static_cast<std::size_t>(B) * N * K1 * d);
  int* row_of = LK_ALLOC(s, int, static_cast<std::size_t>(B) * N);
  int R = 0;
  for (int b = 0; b < B; ++b) {
    if (sample_of[b] < 0) continue;
    for (int i = 0; i < N; ++i) {
      if (in.mask[b * N + i] == 0.0f) continue;
      const float* zi = in.z + (static_cast<std::size_t>(b) * N + i) * d;
      const int best = next_step_label(zi, in.z_next + static_cast<std::size_t>(b) * N * d,
                                       in.mask_next + b * N, N, d);
      if (best < 0) continue;
      float* row = x + static_cast<std::size_t>(R) * in_w;
      std::memcpy(row, zi, sizeof(float) * d);
      if (om.cfg.attention)
        std::memcpy(row + d, in.attn + (static_cast<std::size_t>(b) * N + i) * d,
                    sizeof(float) * d);
      std::memcpy(row + in_w - da, za + sample_of[b] * da, sizeof(float) * da);
      float* cr = cands + static_cast<std::size_t>(R) * K1 * d;
      const int pos = b * N + best;
      std::memcpy(cr, in.z_next + static_cast<std::size_t>(pos) * d, sizeof(float) * d);
      for (int k = 1; k <= K; ++k) {
        // uniform over the (ascending) pool without the positive
        std::uint32_t idx = om.rng.below(static_cast<std::uint32_t>(npool - 1));
        if (pool[idx] >= pos) ++idx;
        const int pick = pool[idx];
        std::memcpy(cr + k * d, in.z_next + static_cast<std::size_t>(pick) * d, sizeof(float) * d);
      }
      row_of[R] = b * N + i;
      ++R;
    }
  }
  if (R == 0) return 0.0f;

  // D = f_model(x) = fc1(LR(fc0(x)))  (eq. 6), then the classification loss (eq. 5)
  float* h = alloc(s, static_cast<std::size_t>(R) * om.cfg.hidden);
  float* D = alloc(s, static_cast<std::size_t>(R) * d);
  f_model(om, x, R, h, D);
  float* dD = alloc(s, static_cast<std::size_t>(R) * d);
  long capped = 0;
  const double loss = contrastive_loss(D, cands, R, K1, d, om.cfg.temperature, om.cfg.cap, scale,
                                       dD, &capped, om.cfg.cap_mode);
  om.capped_fraction = R > 0 ? static_cast<double>(capped) / (static_cast<double>(R) * K1) : 0.0;

  // backward into the head and the DQN's z / attention
  Params& pg = om.params;
  float* dh = alloc(s, static_cast<std::size_t>(R) * om.cfg.hidden);
  backward(pg, om.fc[1], h, dD, R, dh, false, om.pool);
  leaky_relu_backward(h, dh, static_cast<std::int64_t>(R) * om.cfg.hidden);
  float* dx = alloc(s, static_cast<std::size_t>(R) * in_w);
  backward(pg, om.fc[0], x, dh, R, dx, false, om.pool);
  float* dza = LK_ALLOC_ZEROED(s, float, static_cast<std::size_t>(nb) * da);
  for (int r = 0; r < R; ++r) {
    const int bi = row_of[r], b = bi / N;
    const float* g = dx + static_cast<std::size_t>(r) * in_w;
    float* dzi = dz + static_cast<std::size_t>(bi) * d;
    for (int t = 0; t < d; ++t) dzi[t] += g[t];
    if (om.cfg.attention && dattn != nullptr) {
      float* dai = dattn + static_cast<std::size_t>(bi) * d;
      for (int t = 0; t < d; ++t) dai[t] += g[d + t];
    }
    float* dzab = dza + sample_of[b] * da;
    for (int t = 0; t < da; ++t) dzab[t] += g[in_w - da + t];
  }
  float* du = LK_ALLOC_ZEROED(s, float, static_cast<std::size_t>(nb) * da);
  float* dv = LK_ALLOC_ZEROED(s, float, static_cast<std::size_t>(nb) * da);
  hadamard_backward(u, v, dza, static_cast<std::int64_t>(nb) * da, du, dv);
  float* dzc = alloc(s, static_cast<std::size_t>(nb) * d);
  backward(pg, om.w_o, zc, du, nb, dzc, false, om.pool);
  backward(pg, om.w_b, onehot, dv, nb, nullptr, false, om.pool);
  for (int b = 0; b < B; ++b) {
    if (sample_of[b] < 0) continue;
    float* dzi = dz + (static_cast<std::size_t>(b) * N + in.chosen[b]) * d;
    for (int t = 0; t < d; ++t) dzi[t] += dzc[sample_of[b] * d + t];
  }
  return loss;
}

double ocn_loss(const float* z, const float* mask, const float* z_next, const float* mask_next,
                int B, int N, int d, float tau, float cap, float scale, float* dz,
                arena::Arena& scratch, CapMode mode) {
  std::memset(dz, 0, sizeof(float) * B * N * d);
  arena::Mark mark(scratch);
  float* s = alloc(scratch, N);
  float* ds = alloc(scratch, N);
  int* order = LK_ALLOC(scratch, int, N);
  int rows = 0;
  for (int b = 0; b < B; ++b) {
    int nn = 0;
    for (int j = 0; j < N; ++j) nn += mask_next[b * N + j] != 0.0f;
    if (nn < 2) continue;
    for (int i = 0; i < N; ++i) rows += mask[b * N + i] != 0.0f;
  }
  if (rows == 0) return 0.0f;
  double total = 0;
  for (int b = 0; b < B; ++b) {
    int nn = 0;
    for (int j = 0; j < N; ++j) nn += mask_next[b * N + j] != 0.0f;
    if (nn < 2) continue;
    for (int i = 0; i < N; ++i) {
      if (mask[b * N + i] == 0.0f) continue;
      const float* f = z + (static_cast<std::size_t>(b) * N + i) * d;
      // positive: nearest present next-step encoding in L2 (lowest index on ties)
      int best = -1;
      double best_d2 = INFINITY;
      for (int j = 0; j < N; ++j) {
        if (mask_next[b * N + j] == 0.0f) continue;
        const float* g = z_next + (static_cast<std::size_t>(b) * N + j) * d;
        double d2 = 0;
        for (int t = 0; t < d; ++t) d2 += (static_cast<double>(f[t]) - g[t]) * (f[t] - g[t]);
        if (d2 < best_d2) {
          best_d2 = d2;
          best = j;
        }
      }
      int n = 0;
      order[n++] = best;
      for (int j = 0; j < N; ++j)
        if (mask_next[b * N + j] != 0.0f && j != best) order[n++] = j;
      for (int k = 0; k < n; ++k)
        s[k] = static_cast<float>(
            dotf(f, z_next + (static_cast<std::size_t>(b) * N + order[k]) * d, d));
      total += softmax_xent(s, n, 0, tau, cap, ds, scale / rows, mode);
      float* dfi = dz + (static_cast<std::size_t>(b) * N + i) * d;
      for (int k = 0; k < n; ++k) {
        const float* g = z_next + (static_cast<std::size_t>(b) * N + order[k]) * d;
        for (int t = 0; t < d; ++t) dfi[t] += ds[k] * g[t];
      }
    }
  }
  return total / rows;
}

void object_model_predict(ObjectModel& om, const float* z, const float* attn, const float* mask,
                          int chosen, int action, float* pred) {
  const int N = om.n_objects, d = om.d_o, da = om.cfg.d_a, in_w = om.fc[0].in;
  if (chosen < 0 || chosen >= N || mask[chosen] == 0.0f || action < 0 || action >= om.n_actions)
    throw std::invalid_argument("object model: no interaction to predict");
  std::memset(pred, 0, sizeof(float) * N * d);
  arena::Arena& s = om.scratch;
  arena::Mark mark(s);
  float* onehot = LK_ALLOC_ZEROED(s, float, om.n_actions);
  onehot[action] = 1.0f;
  float* u = alloc(s, da);
  float* v = alloc(s, da);
  float* za = alloc(s, da);
  interaction_code(om, z + static_cast<std::size_t>(chosen) * d, onehot, 1, u, v, za);
  float* x = alloc(s, static_cast<std::size_t>(N) * in_w);
  int* row_of = LK_ALLOC(s, int, N);
  int R = 0;
  for (int i = 0; i < N; ++i) {
    if (mask[i] == 0.0f) continue;
    float* row = x + static_cast<std::size_t>(R) * in_w;
    std::memcpy(row, z + static_cast<std::size_t>(i) * d, sizeof(float) * d);
    if (om.cfg.attention)
      std::memcpy(row + d, attn + static_cast<std::size_t>(i) * d, sizeof(float) * d);
    std::memcpy(row + in_w - da, za, sizeof(float) * da);
    row_of[R++] = i;
  }
  float* h = alloc(s, static_cast<std::size_t>(R) * om.cfg.hidden);
  float* D = alloc(s, static_cast<std::size_t>(R) * d);
  f_model(om, x, R, h, D);
  for (int r = 0; r < R; ++r)
    std::memcpy(pred + static_cast<std::size_t>(row_of[r]) * d, D + static_cast<std::size_t>(r) * d,
                sizeof(float) * d);
}

}  // namespace nets
