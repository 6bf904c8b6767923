#include "nets/models.h"

#include <algorithm>
#include <cstring>
#include <stdexcept>
#include <string>

#include "engine/fingerprint.h"
#include "engine/hash.h"

namespace nets {

ModelConfig paper_config() {
  ModelConfig c;
  c.preset = "paper";
  // f_enc^ego: Conv(32-8-4)-Conv(64-4-2)-Conv(64-3-1)-MLP(.-512); on 84x84 the flatten is
  // 7x7x64 = 3136 (the table's 9216 = 12x12x64 is what a 128x128 input would give).
  c.ego.convs.push_back({32, 8, 4, 0});
  c.ego.convs.push_back({64, 4, 2, 0});
  c.ego.convs.push_back({64, 3, 1, 0});
  c.ego.fc_out = 512;
  // f_enc^o: Conv(32-4-2)-Conv(64-4-2)-Conv(64-4-2)-MLP(.-512), padding 1: a 64x64 patch
  // flattens to 8x8x64 = 4096 as in the table; a 32x32 patch to 4x4x64 = 1024.
  c.obj.convs.push_back({32, 4, 2, 1});
  c.obj.convs.push_back({64, 4, 2, 1});
  c.obj.convs.push_back({64, 4, 2, 1});
  c.obj.fc_out = 512;
  return c;
}

ModelConfig compact_config() {
  ModelConfig c;
  c.preset = "compact";
  c.ego.convs.push_back({16, 8, 4, 0});  // 84 -> 20
  c.ego.convs.push_back({32, 4, 2, 0});  // 20 -> 9
  c.ego.fc_out = 256;
  c.obj.convs.push_back({16, 4, 4, 0});  // 32 -> 8
  c.obj.convs.push_back({32, 4, 2, 1});  // 8 -> 4
  c.obj.fc_out = 128;
  c.loc_hidden = 64;
  c.loc_out = 64;
  c.oracle_hidden = 128;
  c.q_hidden = 128;
  c.d_k = 32;
  return c;
}

ModelConfig config_by_name(const char* preset) {
  const std::string p = preset;
  if (p == "paper") return paper_config();
  if (p == "compact") return compact_config();
  throw std::invalid_argument("unknown network preset '" + p + "' (expected paper|compact)");
}

namespace {

void build_encoder(Params& p, const EncoderSpec& spec, int side, Conv2d* convs, int* n, Linear* fc,
                   const char* name) {
  int h = side, w = side, c = 1;
  *n = static_cast<int>(spec.convs.size());
  for (int i = 0; i < *n; ++i) {
    const ConvSpec& s = spec.convs[i];
    convs[i] = make_conv(p, c, s.out, s.k, s.stride, s.pad, h, w, name);
    h = convs[i].hout;
    w = convs[i].wout;
    c = s.out;
    if (h <= 0 || w <= 0) throw std::invalid_argument(std::string(name) + ": input too small");
  }
  *fc = make_linear(p, h * w * c, spec.fc_out, name);
}

// Scratch needed by one forward + backward at max batch: 2.5x the tape (backward holds a
// gradient per activation, plus the attention temporaries), the im2col columns of the
// largest conv (values and gradients), and room for encode_objects next to the tape.
std::size_t scratch_floats(const Model& m) {
  const std::size_t B = m.cfg.max_batch, N = m.cfg.max_objects, BN = B * N;
  std::size_t t = 0, enc = 0, cols = 0;
  for (int i = 0; i < m.n_ego_conv; ++i) {
    t += B * out_size(m.ego_conv[i]);
    const Conv2d& c = m.ego_conv[i];
    cols = std::max(cols, static_cast<std::size_t>(std::max<std::int64_t>(
                              static_cast<std::int64_t>(kConvColumnFloats),
                              static_cast<std::int64_t>(c.hout) * c.wout * c.k * c.k * c.cin)));
  }
  for (int i = 0; i < m.n_obj_conv; ++i) {
    enc += BN * out_size(m.obj_conv[i]);
    const Conv2d& c = m.obj_conv[i];
    cols = std::max(cols, static_cast<std::size_t>(std::max<std::int64_t>(
                              static_cast<std::int64_t>(kConvColumnFloats),
                              static_cast<std::int64_t>(c.hout) * c.wout * c.k * c.k * c.cin)));
  }
  enc += BN * (m.cfg.oracle_hidden + oracle_encoded(m.cfg) + m.d_o);
  enc += BN * (m.obj_in_floats + m.d_o + 1);  // gathered inputs, scattered Z, row index
  t += enc + B * (m.cfg.ego.fc_out + 2 * m.cfg.loc_hidden + m.d_ctx);
  t += BN * (3 * m.cfg.d_k + N + m.d_o) + B * (m.cfg.d_k + N + m.d_o);
  t += BN * (m.d_int_in + 2 * m.cfg.q_hidden + m.cfg.n_int);
  t += B * (m.d_nav_in + 2 * m.cfg.q_hidden + m.cfg.n_nav);
  t += static_cast<std::size_t>(max_row_ranges(static_cast<std::int64_t>(BN))) *
       (sizeof(RowRange) / sizeof(float));  // the Q_int head's row ranges
  // and its gathered rows (during the forward pass only)
  const std::size_t gathered = BN * (m.d_int_in + 2 * m.cfg.q_hidden + m.cfg.n_int);
  const std::size_t slack = 256 * (arena::kAlign / sizeof(float));
  // attention backward's dS, one slot per pool thread (any pool attached later)
  const std::size_t ds = static_cast<std::size_t>(kMaxThreads) * ((N * N + 15) & ~std::size_t{15});
  return t * 5 / 2 + gathered + enc + 2 * cols + BN * 4 * (m.cfg.d_k + m.d_o) + ds + slack;
}

float* alloc(arena::Arena& a, std::size_t n) {
  return LK_ALLOC(a, float, n);
}

// conv stack + fc, each followed by LeakyReLU; acts[i] = conv i output, returns the code.
float* encode_pixels(const Params& p, const Conv2d* convs, int n, const Linear& fc, const float* x,
                     int rows, float** acts, arena::Arena& scratch, ThreadPool* pool) {
  const float* cur = x;
  for (int i = 0; i < n; ++i) {
    float* y = alloc(scratch, static_cast<std::size_t>(rows) * out_size(convs[i]));
    forward(p, convs[i], cur, rows, y, scratch, Act::kLeaky, pool);
    if (acts != nullptr) acts[i] = y;
    cur = y;
  }
  float* z = alloc(scratch, static_cast<std::size_t>(rows) * fc.out);
  forward(p, fc, cur, rows, z, Act::kLeaky, pool);
  return z;
}

void backward_pixels(Params& p, const Conv2d* convs, int n, const Linear& fc, const float* x,
                     float* const* acts, const float* z, float* dz, int rows, arena::Arena& scratch,
                     ThreadPool* pool) {
  leaky_relu_backward(z, dz, static_cast<std::int64_t>(rows) * fc.out);
  const float* last_in = n > 0 ? acts[n - 1] : x;
  float* d = n > 0 ? alloc(scratch, static_cast<std::size_t>(rows) * fc.in) : nullptr;
  backward(p, fc, last_in, dz, rows, d, false, pool);
  for (int i = n - 1; i >= 0; --i) {
    leaky_relu_backward(acts[i], d, static_cast<std::int64_t>(rows) * out_size(convs[i]));
    float* dx =
        i > 0 ? alloc(scratch, static_cast<std::size_t>(rows) * in_size(convs[i])) : nullptr;
    backward(p, convs[i], i > 0 ? acts[i - 1] : x, d, rows, dx, scratch, pool);
    d = dx;
  }
}

// three-layer Q head: fc0-LR-fc1-LR-fc2
void head_forward(const Params& p, const Linear* fc, const float* x, int rows, float** h, float* q,
                  arena::Arena& scratch, ThreadPool* pool) {
  h[0] = alloc(scratch, static_cast<std::size_t>(rows) * fc[0].out);
  forward(p, fc[0], x, rows, h[0], Act::kLeaky, pool);
  h[1] = alloc(scratch, static_cast<std::size_t>(rows) * fc[1].out);
  forward(p, fc[1], h[0], rows, h[1], Act::kLeaky, pool);
  forward(p, fc[2], h[1], rows, q, Act::kNone, pool);
}

// The Q_int head on the rows of present objects only (mask != 0), cut so that each of them
// gets the bits of the whole head (nets/gemm.h needed_row_ranges); the other rows of h and q
// are 0. Backward is the whole head's: an absent row's gradient is 0, so its activations add
// nothing to any sum, whatever they are (0 here, computed values before).
// h[0], h[1] and q are the caller's (allocated before this call's scratch mark).
void head_forward_present(const Params& p, const Linear* fc, const float* x, const float* mask,
                          int rows, float* const* h, float* q, arena::Arena& scratch,
                          ThreadPool* pool) {
  arena::Mark mark(scratch);
  RowRange* ranges = LK_ALLOC(scratch, RowRange, max_row_ranges(rows));
  std::int64_t min_rows = 4;
  for (int i = 0; i < 3; ++i) min_rows = std::max(min_rows, min_range_rows(fc[i].in, fc[i].out));
  const int n = needed_row_ranges(mask, rows, min_rows, ranges);
  // the layers run on the ranges' rows gathered, each layer packing its weights once per call
  const std::size_t g = static_cast<std::size_t>(gathered_rows(ranges, n));
  float* xg = alloc(scratch, std::max<std::size_t>(g, 1) * fc[0].in);
  float* hg[2];
  for (int i = 0; i < 2; ++i) hg[i] = alloc(scratch, std::max<std::size_t>(g, 1) * fc[i].out);
  float* qg = alloc(scratch, std::max<std::size_t>(g, 1) * fc[2].out);
  gather_rows(x, fc[0].in, ranges, n, xg);
  forward_gathered(p, fc[0], xg, hg[0], ranges, n, min_rows, Act::kLeaky, pool);
  forward_gathered(p, fc[1], hg[0], hg[1], ranges, n, min_rows, Act::kLeaky, pool);
  forward_gathered(p, fc[2], hg[1], qg, ranges, n, min_rows, Act::kNone, pool);
  for (int i = 0; i < 2; ++i) scatter_rows(hg[i], fc[i].out, ranges, n, rows, h[i]);
  scatter_rows(qg, fc[2].out, ranges, n, rows, q);
}

float* head_backward(Params& p, const Linear* fc, const float* x, float* const* h, const float* dq,
                     int rows, arena::Arena& scratch, ThreadPool* pool) {
  float* d1 = alloc(scratch, static_cast<std::size_t>(rows) * fc[1].out);
  backward(p, fc[2], h[1], dq, rows, d1, false, pool);
  leaky_relu_backward(h[1], d1, static_cast<std::int64_t>(rows) * fc[1].out);
  float* d0 = alloc(scratch, static_cast<std::size_t>(rows) * fc[0].out);
  backward(p, fc[1], h[0], d1, rows, d0, false, pool);
  leaky_relu_backward(h[0], d0, static_cast<std::int64_t>(rows) * fc[0].out);
  float* dx = alloc(scratch, static_cast<std::size_t>(rows) * fc[0].in);
  backward(p, fc[0], x, d0, rows, dx, false, pool);
  return dx;
}

void add(float* y, const float* x, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i) y[i] += x[i];
}

void check_batch(const Model& m, int B) {
  if (B < 1 || B > m.cfg.max_batch)
    throw std::invalid_argument("nets: batch " + std::to_string(B) + " outside 1..max_batch " +
                                std::to_string(m.cfg.max_batch));
}

// Object encoder on [rows] objects (pixels or oracle); tape pointers optional.
float* encode_objects_into(Model& m, const float* objects, int rows, float** acts,
                           float** obj_in_out) {
  if (m.cfg.objects == ObjectInput::kPixels)
    return encode_pixels(m.params, m.obj_conv, m.n_obj_conv, m.obj_fc, objects, rows, acts,
                         m.scratch, m.pool);
  // The category is an index, so it goes in one-hot: as a raw number "toaster" would be a
  // magnitude the MLP has to carve into categories. An index outside the table (or NaN)
  // encodes as no category. kOracleCategory keeps the one-hot only.
  const int F = m.cfg.oracle_features, C = m.cfg.oracle_categories, W = oracle_encoded(m.cfg);
  float* x = alloc(m.scratch, static_cast<std::size_t>(rows) * W);
  std::memset(x, 0, sizeof(float) * rows * W);
  const bool all = m.cfg.objects == ObjectInput::kOracle;
  for (int r = 0; r < rows; ++r) {
    const float* in = objects + static_cast<std::size_t>(r) * F;
    float* out = x + static_cast<std::size_t>(r) * W;
    if (in[0] >= 0.0f && in[0] < static_cast<float>(C)) out[static_cast<int>(in[0])] = 1.0f;
    if (all) std::memcpy(out + C, in + 1, sizeof(float) * (F - 1));
  }
  if (obj_in_out != nullptr) *obj_in_out = x;
  float* h = alloc(m.scratch, static_cast<std::size_t>(rows) * m.oracle_fc[0].out);
  forward(m.params, m.oracle_fc[0], x, rows, h, Act::kLeaky, m.pool);
  if (acts != nullptr) acts[0] = h;
  float* z = alloc(m.scratch, static_cast<std::size_t>(rows) * m.oracle_fc[1].out);
  forward(m.params, m.oracle_fc[1], h, rows, z, Act::kLeaky, m.pool);
  return z;
}

// Copies the present objects' inputs (mask != 0; all when mask is null) into scratch rows.
int gather_present(Model& m, const float* objects, const float* mask, int rows, int* present,
                   const float** gathered) {
  int R = 0;
  for (int r = 0; r < rows; ++r)
    if (mask == nullptr || mask[r] != 0.0f) present[R++] = r;
  const std::size_t w = m.obj_in_floats;
  float* g = alloc(m.scratch, std::max<std::size_t>(R, 1) * w);
  for (int k = 0; k < R; ++k)
    std::memcpy(g + k * w, objects + static_cast<std::size_t>(present[k]) * w, sizeof(float) * w);
  *gathered = g;
  return R;
}

}  // namespace

Model::Model(const ModelConfig& c, std::uint64_t seed) : cfg(c) {
  engine::pin_eigen_cache_sizes();
  if (cfg.max_objects < 1 || cfg.max_batch < 1) throw std::invalid_argument("nets: bad capacity");
  if (cfg.ego_size < 1 || cfg.loc_in < 1 || cfg.oracle_features < 1 || cfg.oracle_categories < 1)
    throw std::invalid_argument("nets: bad observation shape");
  Params& p = params;
  build_encoder(p, cfg.ego, cfg.ego_size, ego_conv, &n_ego_conv, &ego_fc, "ego");
  if (cfg.objects == ObjectInput::kPixels) {
    build_encoder(p, cfg.obj, cfg.patch, obj_conv, &n_obj_conv, &obj_fc, "obj");
    obj_in_floats = cfg.patch * cfg.patch;
  } else {
    oracle_fc[0] = make_linear(p, oracle_encoded(cfg), cfg.oracle_hidden, "oracle.0");
    oracle_fc[1] = make_linear(p, cfg.oracle_hidden, cfg.obj.fc_out, "oracle.1");
    obj_in_floats = cfg.oracle_features;
  }
  d_o = cfg.obj.fc_out;
  loc_fc[0] = make_linear(p, cfg.loc_in, cfg.loc_hidden, "loc.0");
  loc_fc[1] = make_linear(p, cfg.loc_hidden, cfg.loc_out, "loc.1");
  d_ctx = cfg.ego.fc_out + cfg.loc_out;
  if (cfg.variant == Variant::kAttention) {
    wq1 = make_linear(p, d_o, cfg.d_k, "attn.wq1");
    wk1 = make_linear(p, d_o, cfg.d_k, "attn.wk1");
    wq2 = make_linear(p, d_ctx, cfg.d_k, "attn.wq2");
    wk2 = make_linear(p, d_o, cfg.d_k, "attn.wk2");
  }
  const bool pooled = cfg.variant != Variant::kNoAttention;
  d_int_in = d_o + (pooled ? d_o : 0) + d_ctx;
  d_nav_in = d_ctx + (pooled ? d_o : 0);
  q_int_fc[0] = make_linear(p, d_int_in, cfg.q_hidden, "q_int.0");
  q_int_fc[1] = make_linear(p, cfg.q_hidden, cfg.q_hidden, "q_int.1");
  q_int_fc[2] = make_linear(p, cfg.q_hidden, cfg.n_int, "q_int.2");
  q_nav_fc[0] = make_linear(p, d_nav_in, cfg.q_hidden, "q_nav.0");
  q_nav_fc[1] = make_linear(p, cfg.q_hidden, cfg.q_hidden, "q_nav.1");
  q_nav_fc[2] = make_linear(p, cfg.q_hidden, cfg.n_nav, "q_nav.2");
  finalize(p);

  // init in declaration order from one stream of the seed
  engine::Rng rng = engine::Rng::from_seed(seed, 0x6e657473 /* "nets" */);
  for (int i = 0; i < n_ego_conv; ++i) init(p, ego_conv[i], rng);
  init(p, ego_fc, rng);
  if (cfg.objects == ObjectInput::kPixels) {
    for (int i = 0; i < n_obj_conv; ++i) init(p, obj_conv[i], rng);
    init(p, obj_fc, rng);
  } else {
    init(p, oracle_fc[0], rng);
    init(p, oracle_fc[1], rng);
  }
  init(p, loc_fc[0], rng);
  init(p, loc_fc[1], rng);
  if (cfg.variant == Variant::kAttention) {
    init(p, wq1, rng);
    init(p, wk1, rng);
    init(p, wq2, rng);
    init(p, wk2, rng);
  }
  for (const Linear& l : q_int_fc) init(p, l, rng);
  for (const Linear& l : q_nav_fc) init(p, l, rng);

  scratch.init(scratch_floats(*this) * sizeof(float), "nets scratch");
}

QOut forward(Model& m, const Batch& in) {
  check_batch(m, in.B);
  const int B = in.B, N = m.cfg.max_objects, BN = B * N;
  m.scratch.reset();
  Tape& t = m.tape;
  t = Tape{};
  t.B = B;
  t.ego_in = in.ego;
  t.loc_in = in.loc;
  t.mask = in.mask;
  const Params& p = m.params;
  arena::Arena& s = m.scratch;

  // context: [f_enc^ego(ego), f_enc^loc(loc)]
  ThreadPool* pool = m.pool;
  t.z_ego = encode_pixels(p, m.ego_conv, m.n_ego_conv, m.ego_fc, in.ego, B, t.ego_act, s, pool);
  t.loc_act[0] = alloc(s, static_cast<std::size_t>(B) * m.loc_fc[0].out);
  forward(p, m.loc_fc[0], in.loc, B, t.loc_act[0], Act::kLeaky, pool);
  t.loc_act[1] = alloc(s, static_cast<std::size_t>(B) * m.loc_fc[1].out);
  forward(p, m.loc_fc[1], t.loc_act[0], B, t.loc_act[1], Act::kLeaky, pool);
  t.ctx = alloc(s, static_cast<std::size_t>(B) * m.d_ctx);
  {
    const float* parts[2] = {t.z_ego, t.loc_act[1]};
    const int widths[2] = {m.cfg.ego.fc_out, m.cfg.loc_out};
    concat_rows(parts, widths, 2, B, t.ctx);
  }

  // objects: only present ones are encoded (gathered), absent rows of Z are zero
  const float* objects = m.cfg.objects == ObjectInput::kPixels ? in.patches : in.oracle;
  t.present = LK_ALLOC(s, int, BN);
  t.n_present = gather_present(m, objects, in.mask, BN, t.present, &t.obj_in);
  t.z = LK_ALLOC_ZEROED(s, float, static_cast<std::size_t>(BN) * m.d_o);
  if (t.n_present > 0) {
    float* obj_in = const_cast<float*>(t.obj_in);
    t.z_present = encode_objects_into(m, t.obj_in, t.n_present, t.obj_act, &obj_in);
    t.obj_in = obj_in;
    for (int k = 0; k < t.n_present; ++k)
      std::memcpy(t.z + static_cast<std::size_t>(t.present[k]) * m.d_o,
                  t.z_present + static_cast<std::size_t>(k) * m.d_o, sizeof(float) * m.d_o);
  }

  // pooling over objects: attention (eq. 1 and eq. 3) or the masked mean
  const int dk = m.cfg.d_k, d_o = m.d_o;
  if (m.cfg.variant == Variant::kAttention) {
    t.q1 = alloc(s, static_cast<std::size_t>(BN) * dk);
    t.k1 = alloc(s, static_cast<std::size_t>(BN) * dk);
    forward(p, m.wq1, t.z, BN, t.q1, Act::kNone, pool);
    forward(p, m.wk1, t.z, BN, t.k1, Act::kNone, pool);
    t.p1 = alloc(s, static_cast<std::size_t>(BN) * N);
    t.a1 = alloc(s, static_cast<std::size_t>(BN) * d_o);
    attention_forward(t.q1, t.k1, t.z, in.mask, B, N, N, dk, d_o, t.p1, t.a1, pool);
    t.q2 = alloc(s, static_cast<std::size_t>(B) * dk);
    t.k2 = alloc(s, static_cast<std::size_t>(BN) * dk);
    forward(p, m.wq2, t.ctx, B, t.q2, Act::kNone, pool);
    forward(p, m.wk2, t.z, BN, t.k2, Act::kNone, pool);
    t.p2 = alloc(s, static_cast<std::size_t>(B) * N);
    t.a2 = alloc(s, static_cast<std::size_t>(B) * d_o);
    attention_forward(t.q2, t.k2, t.z, in.mask, B, 1, N, dk, d_o, t.p2, t.a2, pool);
  } else if (m.cfg.variant == Variant::kMeanPool) {
    t.a2 = alloc(s, static_cast<std::size_t>(B) * d_o);
    masked_mean(t.z, in.mask, B, N, d_o, t.a2);
    t.a1 = alloc(s, static_cast<std::size_t>(BN) * d_o);
    for (int r = 0; r < BN; ++r)
      std::memcpy(t.a1 + static_cast<std::size_t>(r) * d_o,
                  t.a2 + static_cast<std::size_t>(r / N) * d_o, sizeof(float) * d_o);
  }

  // Q_int(o_i) = f_int([z_i, A(z_i, Z), z_ctx])  (eq. 2)
  t.int_in = alloc(s, static_cast<std::size_t>(BN) * m.d_int_in);
  for (int r = 0; r < BN; ++r) {
    float* row = t.int_in + static_cast<std::size_t>(r) * m.d_int_in;
    std::memcpy(row, t.z + static_cast<std::size_t>(r) * d_o, sizeof(float) * d_o);
    row += d_o;
    if (t.a1 != nullptr) {
      std::memcpy(row, t.a1 + static_cast<std::size_t>(r) * d_o, sizeof(float) * d_o);
      row += d_o;
    }
    std::memcpy(row, t.ctx + static_cast<std::size_t>(r / N) * m.d_ctx, sizeof(float) * m.d_ctx);
  }
  t.q_int = alloc(s, static_cast<std::size_t>(BN) * m.cfg.n_int);
  for (int i = 0; i < 2; ++i) t.int_h[i] = alloc(s, static_cast<std::size_t>(BN) * m.cfg.q_hidden);
  head_forward_present(p, m.q_int_fc, t.int_in, in.mask, BN, t.int_h, t.q_int, s, pool);

  // Q_nav = f_nav([z_ctx, A(z_ctx, Z)])  (eq. 3)
  t.nav_in = alloc(s, static_cast<std::size_t>(B) * m.d_nav_in);
  if (t.a2 != nullptr) {
    const float* parts[2] = {t.ctx, t.a2};
    const int widths[2] = {m.d_ctx, d_o};
    concat_rows(parts, widths, 2, B, t.nav_in);
  } else {
    std::memcpy(t.nav_in, t.ctx, sizeof(float) * B * m.d_ctx);
  }
  t.q_nav = alloc(s, static_cast<std::size_t>(B) * m.cfg.n_nav);
  head_forward(p, m.q_nav_fc, t.nav_in, B, t.nav_h, t.q_nav, s, pool);
  return QOut{t.q_int, t.q_nav};
}

void backward(Model& m, const float* dq_int, const float* dq_nav, const ExtraGrads* extra) {
  const Tape& t = m.tape;
  const int B = t.B, N = m.cfg.max_objects, BN = B * N;
  if (B == 0) throw std::logic_error("nets::backward without forward");
  arena::Arena& s = m.scratch;
  arena::Mark mark(s);
  Params& p = m.params;
  const int dk = m.cfg.d_k, d_o = m.d_o, n_int = m.cfg.n_int;

  // absent objects' Q rows carry no gradient
  float* dqi = alloc(s, static_cast<std::size_t>(BN) * n_int);
  for (int r = 0; r < BN; ++r)
    for (int a = 0; a < n_int; ++a)
      dqi[r * n_int + a] = t.mask[r] != 0.0f ? dq_int[r * n_int + a] : 0.0f;
  ThreadPool* pool = m.pool;
  const float* dint = head_backward(p, m.q_int_fc, t.int_in, t.int_h, dqi, BN, s, pool);
  const float* dnav = head_backward(p, m.q_nav_fc, t.nav_in, t.nav_h, dq_nav, B, s, pool);

  float* dz = LK_ALLOC_ZEROED(s, float, static_cast<std::size_t>(BN) * d_o);
  float* dctx = LK_ALLOC_ZEROED(s, float, static_cast<std::size_t>(B) * m.d_ctx);
  float* da1 = t.a1 ? LK_ALLOC_ZEROED(s, float, static_cast<std::size_t>(BN) * d_o) : nullptr;
  float* da2 = t.a2 ? LK_ALLOC_ZEROED(s, float, static_cast<std::size_t>(B) * d_o) : nullptr;
  for (int r = 0; r < BN; ++r) {
    const float* row = dint + static_cast<std::size_t>(r) * m.d_int_in;
    add(dz + static_cast<std::size_t>(r) * d_o, row, d_o);
    row += d_o;
    if (da1 != nullptr) {
      add(da1 + static_cast<std::size_t>(r) * d_o, row, d_o);
      row += d_o;
    }
    add(dctx + static_cast<std::size_t>(r / N) * m.d_ctx, row, m.d_ctx);
  }
  for (int b = 0; b < B; ++b) {
    const float* row = dnav + static_cast<std::size_t>(b) * m.d_nav_in;
    add(dctx + static_cast<std::size_t>(b) * m.d_ctx, row, m.d_ctx);
    if (da2 != nullptr) add(da2 + static_cast<std::size_t>(b) * d_o, row + m.d_ctx, d_o);
  }
  if (extra != nullptr) {
    if (extra->dz_objects != nullptr)
      add(dz, extra->dz_objects, static_cast<std::size_t>(BN) * d_o);
    if (extra->dattention != nullptr && da1 != nullptr)
      add(da1, extra->dattention, static_cast<std::size_t>(BN) * d_o);
  }

  if (m.cfg.variant == Variant::kAttention) {
    float* dq = alloc(s, static_cast<std::size_t>(BN) * dk);
    float* dkey = alloc(s, static_cast<std::size_t>(BN) * dk);
    float* dv = alloc(s, static_cast<std::size_t>(BN) * d_o);
    // eq. 3: query from the context
    attention_backward(t.q2, t.k2, t.z, t.p2, da2, B, 1, N, dk, d_o, dq, dkey, dv, s, pool);
    add(dz, dv, static_cast<std::size_t>(BN) * d_o);
    backward(p, m.wk2, t.z, dkey, BN, dz, true, pool);
    backward(p, m.wq2, t.ctx, dq, B, dctx, true, pool);
    // eq. 1: queries from the objects
    attention_backward(t.q1, t.k1, t.z, t.p1, da1, B, N, N, dk, d_o, dq, dkey, dv, s, pool);
    add(dz, dv, static_cast<std::size_t>(BN) * d_o);
    backward(p, m.wq1, t.z, dq, BN, dz, true, pool);
    backward(p, m.wk1, t.z, dkey, BN, dz, true, pool);
  } else if (m.cfg.variant == Variant::kMeanPool) {
    for (int r = 0; r < BN; ++r)
      add(da2 + static_cast<std::size_t>(r / N) * d_o, da1 + static_cast<std::size_t>(r) * d_o,
          d_o);
    masked_mean_backward(da2, t.mask, B, N, d_o, dz, true);
  }

  // object encoder, on the present rows only
  const int R = t.n_present;
  if (R > 0) {
    float* dzp = alloc(s, static_cast<std::size_t>(R) * d_o);
    for (int k = 0; k < R; ++k)
      std::memcpy(dzp + static_cast<std::size_t>(k) * d_o,
                  dz + static_cast<std::size_t>(t.present[k]) * d_o, sizeof(float) * d_o);
    if (m.cfg.objects == ObjectInput::kPixels) {
      backward_pixels(p, m.obj_conv, m.n_obj_conv, m.obj_fc, t.obj_in, t.obj_act, t.z_present, dzp,
                      R, s, pool);
    } else {
      leaky_relu_backward(t.z_present, dzp, static_cast<std::int64_t>(R) * d_o);
      float* dh = alloc(s, static_cast<std::size_t>(R) * m.oracle_fc[0].out);
      backward(p, m.oracle_fc[1], t.obj_act[0], dzp, R, dh, false, pool);
      leaky_relu_backward(t.obj_act[0], dh, static_cast<std::int64_t>(R) * m.oracle_fc[0].out);
      backward(p, m.oracle_fc[0], t.obj_in, dh, R, nullptr, false, pool);
    }
  }

  // context: split into ego and location parts
  const int de = m.cfg.ego.fc_out, dl = m.cfg.loc_out;
  float* dego = alloc(s, static_cast<std::size_t>(B) * de);
  float* dloc = alloc(s, static_cast<std::size_t>(B) * dl);
  {
    float* parts[2] = {dego, dloc};
    const int widths[2] = {de, dl};
    split_rows_grad(dctx, parts, widths, 2, B, false);
  }
  backward_pixels(p, m.ego_conv, m.n_ego_conv, m.ego_fc, t.ego_in, t.ego_act, t.z_ego, dego, B, s,
                  pool);
  leaky_relu_backward(t.loc_act[1], dloc, static_cast<std::int64_t>(B) * dl);
  float* dl0 = alloc(s, static_cast<std::size_t>(B) * m.loc_fc[0].out);
  backward(p, m.loc_fc[1], t.loc_act[0], dloc, B, dl0, false, pool);
  leaky_relu_backward(t.loc_act[0], dl0, static_cast<std::int64_t>(B) * m.loc_fc[0].out);
  backward(p, m.loc_fc[0], t.loc_in, dl0, B, nullptr, false, pool);
}

void encode_objects(Model& m, const float* objects, const float* mask, int B, float* z) {
  check_batch(m, B);
  arena::Mark mark(m.scratch);
  const int BN = B * m.cfg.max_objects;
  int* present = LK_ALLOC(m.scratch, int, BN);
  const float* gathered = nullptr;
  const int R = gather_present(m, objects, mask, BN, present, &gathered);
  std::memset(z, 0, sizeof(float) * BN * m.d_o);
  if (R == 0) return;
  const float* out = encode_objects_into(m, gathered, R, nullptr, nullptr);
  for (int k = 0; k < R; ++k)
    std::memcpy(z + static_cast<std::size_t>(present[k]) * m.d_o,
                out + static_cast<std::size_t>(k) * m.d_o, sizeof(float) * m.d_o);
}

namespace {
double linear_macs(const Linear& l, double rows) {
  return rows * l.in * l.out;
}
double conv_macs(const Conv2d& c, double n) {
  return n * c.hout * c.wout * static_cast<double>(c.k) * c.k * c.cin * c.cout;
}
}  // namespace

FlopCount count_flops(const Model& m, int B) {
  const double BN = static_cast<double>(B) * m.cfg.max_objects, Bd = B, N = m.cfg.max_objects;
  FlopCount f;
  double conv = 0, conv_first = 0, dense = 0;
  for (int i = 0; i < m.n_ego_conv; ++i) {
    conv += conv_macs(m.ego_conv[i], Bd);
    if (i == 0) conv_first += conv_macs(m.ego_conv[i], Bd);
  }
  for (int i = 0; i < m.n_obj_conv; ++i) {
    conv += conv_macs(m.obj_conv[i], BN);
    if (i == 0) conv_first += conv_macs(m.obj_conv[i], BN);
  }
  dense += linear_macs(m.ego_fc, Bd) + linear_macs(m.loc_fc[0], Bd) + linear_macs(m.loc_fc[1], Bd);
  if (m.cfg.objects == ObjectInput::kPixels)
    dense += linear_macs(m.obj_fc, BN);
  else
    dense += linear_macs(m.oracle_fc[0], BN) + linear_macs(m.oracle_fc[1], BN);
  if (m.cfg.variant == Variant::kAttention) {
    dense += linear_macs(m.wq1, BN) + linear_macs(m.wk1, BN) + linear_macs(m.wk2, BN) +
             linear_macs(m.wq2, Bd);
    dense += BN * N * (m.cfg.d_k + m.d_o) + Bd * N * (m.cfg.d_k + m.d_o);
  }
  for (const Linear& l : m.q_int_fc) dense += linear_macs(l, BN);
  for (const Linear& l : m.q_nav_fc) dense += linear_macs(l, Bd);
  f.conv_forward = 2 * conv;
  f.forward = 2 * (conv + dense);
  f.conv_update = 2 * (3 * conv - conv_first);  // no pixel gradient for the first conv
  f.update = f.conv_update + 2 * 3 * dense;
  return f;
}

// oracle_features and oracle_categories are not hashed: agent/ fixes them to the kitchen's
// observation contract, and leaving them out keeps the hash of every stored checkpoint.
std::uint64_t hash_config(const ModelConfig& c) {
  engine::Hasher h;
  h.add(c.preset, std::strlen(c.preset));
  h.add_pod(c.variant);
  h.add_pod(c.objects);
  h.add_pod(c.max_batch);
  h.add_pod(c.max_objects);
  h.add_pod(c.ego_size);
  h.add_pod(c.patch);
  for (const EncoderSpec* e : {&c.ego, &c.obj}) {
    for (const ConvSpec& s : e->convs) h.add_pod(s);
    h.add_pod(e->fc_out);
  }
  h.add_pod(c.loc_in);
  h.add_pod(c.loc_hidden);
  h.add_pod(c.loc_out);
  h.add_pod(c.oracle_hidden);
  h.add_pod(c.q_hidden);
  h.add_pod(c.n_int);
  h.add_pod(c.n_nav);
  h.add_pod(c.d_k);
  return h.finish();
}

}  // namespace nets
