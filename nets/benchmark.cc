#include "nets/benchmark.h"

#include <Eigen/Core>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <vector>

#include "arena/alloc_counter.h"
#include "engine/json.h"
#include "engine/rng.h"

namespace nets {

namespace {

// CPU time of the process (every pool thread; the same as the thread's with one): on a shared
// machine it moves far less with the load than wall time.
double cpu_ms() {
  timespec ts;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

double now_ms() {
  using namespace std::chrono;
  return duration<double, std::milli>(steady_clock::now().time_since_epoch()).count();
}

void fill(std::vector<float>& v, engine::Rng& rng, float lo, float hi) {
  for (float& x : v) x = rng.uniformf(lo, hi);
}

double measure_sgemm_gflops() {
  const int n = 1024;
  Eigen::MatrixXf a = Eigen::MatrixXf::Random(n, n), b = Eigen::MatrixXf::Random(n, n), c(n, n);
  c.noalias() = a * b;  // warm-up
  const int reps = 4;
  const double t0 = now_ms();
  for (int i = 0; i < reps; ++i) c.noalias() = a * b;
  const double ms = (now_ms() - t0) / reps;
  volatile float sink = c(0, 0);
  (void)sink;
  return 2.0 * n * n * n / (ms * 1e6);
}

// Every conv layer of the model, forward + backward at the update's shapes.
double time_convs(Model& m, int B, int reps) {
  const int BN = B * m.cfg.max_objects;
  std::vector<float> x, y, dx;
  double total = 0;
  for (int pass = 0; pass < 2; ++pass) {
    const Conv2d* convs = pass == 0 ? m.ego_conv : m.obj_conv;
    const int n = pass == 0 ? m.n_ego_conv : m.n_obj_conv;
    const int rows = pass == 0 ? B : BN;
    for (int i = 0; i < n; ++i) {
      const Conv2d& c = convs[i];
      x.assign(static_cast<std::size_t>(rows) * in_size(c), 0.5f);
      y.assign(static_cast<std::size_t>(rows) * out_size(c), 0.25f);
      dx.assign(x.size(), 0.0f);
      forward(m.params, c, x.data(), rows, y.data(), m.scratch, Act::kNone, m.pool);  // warm-up
      const double t0 = now_ms();
      for (int r = 0; r < reps; ++r) {
        forward(m.params, c, x.data(), rows, y.data(), m.scratch, Act::kNone, m.pool);
        backward(m.params, c, x.data(), y.data(), rows, i > 0 ? dx.data() : nullptr, m.scratch,
                 m.pool);
      }
      total += (now_ms() - t0) / reps;
    }
  }
  return total;
}

}  // namespace

BenchResult run_update_bench(const BenchOptions& o) {
  ModelConfig cfg = config_by_name(o.preset.c_str());
  cfg.variant = o.variant;
  cfg.max_batch = o.batch;
  cfg.max_objects = o.objects;
  Model m(cfg, 1);
  ThreadPool pool(o.threads);
  m.pool = &pool;
  const int B = o.batch, N = o.objects;
  engine::Rng rng = engine::Rng::from_seed(2);
  std::vector<float> ego(static_cast<std::size_t>(B) * cfg.ego_size * cfg.ego_size),
      loc(B * cfg.loc_in), patches(static_cast<std::size_t>(B) * N * cfg.patch * cfg.patch),
      mask(B * N, 1.0f), dqi(B * N * cfg.n_int), dqn(B * cfg.n_nav);
  const int present = o.present < 0 ? N : std::min(o.present, N);
  for (int b = 0; b < B; ++b)
    for (int j = 0; j < present; ++j) mask[b * N + j] = 1.0f;
  fill(ego, rng, 0, 1);
  fill(loc, rng, -1, 1);
  fill(patches, rng, 0, 1);
  fill(dqi, rng, -0.01f, 0.01f);
  fill(dqn, rng, -0.01f, 0.01f);
  Batch in{ego.data(), loc.data(), patches.data(), nullptr, mask.data(), B};
  AdamState adam;
  AdamConfig acfg;
  auto update = [&] {
    forward(m, in);
    zero_grad(m.params);
    backward(m, dqi.data(), dqn.data());
    clip_grad_norm(m.params, 0.076f);
    adam_step(m.params, adam, acfg);
  };
  update();  // warm-up
  BenchResult r;
  r.preset = o.preset;
  r.batch = B;
  r.objects = N;
  r.present = present;
  r.updates = o.updates;
  r.threads = o.threads;
  for (const ParamInfo& t : m.params.tensors) r.params += t.ref.size;
  {
    arena::AllocGuard guard;
    const double t0 = now_ms(), c0 = cpu_ms();
    for (int i = 0; i < o.updates; ++i) update();
    r.ms_per_update = (now_ms() - t0) / o.updates;
    r.cpu_ms_per_update = (cpu_ms() - c0) / o.updates;
    r.allocs_per_update = static_cast<double>(guard.allocations()) / o.updates;
  }
  {
    const double t0 = now_ms();
    for (int i = 0; i < o.updates; ++i) forward(m, in);
    r.ms_forward = (now_ms() - t0) / o.updates;
  }
  r.scratch_high_water = m.scratch.high_water();
  r.scratch_capacity = m.scratch.capacity();
  const FlopCount f = count_flops(m, B);
  r.gflop_per_update = f.update / 1e9;
  r.gflops = f.update / (r.ms_per_update * 1e6);
  r.conv_ms_per_update = time_convs(m, B, std::max(1, o.updates / 2));
  r.conv_gflops = f.conv_update / (r.conv_ms_per_update * 1e6);
  r.conv_share_of_update = r.conv_ms_per_update / r.ms_per_update;
  if (o.measure_sgemm) {
    r.sgemm_gflops = measure_sgemm_gflops();
    r.conv_fraction_of_sgemm = r.conv_gflops / r.sgemm_gflops;
  }
  return r;
}

std::string to_json(const BenchResult& r) {
  engine::Json j;
  j["bench"] = "nets";
  j["preset"] = r.preset;
  j["batch"] = r.batch;
  j["objects"] = r.objects;
  j["present"] = r.present;
  j["updates"] = r.updates;
  j["threads"] = r.threads;
  j["params"] = r.params;
  j["ms_per_update"] = engine::decimals(r.ms_per_update, 3);
  j["cpu_ms_per_update"] = engine::decimals(r.cpu_ms_per_update, 3);
  j["ms_forward"] = engine::decimals(r.ms_forward, 3);
  j["gflop_per_update"] = engine::decimals(r.gflop_per_update, 4);
  j["gflops"] = engine::decimals(r.gflops, 3);
  j["allocs_per_update"] = engine::decimals(r.allocs_per_update, 3);
  j["scratch_high_water"] = r.scratch_high_water;
  j["scratch_capacity"] = r.scratch_capacity;
  j["conv_ms_per_update"] = engine::decimals(r.conv_ms_per_update, 3);
  j["conv_gflops"] = engine::decimals(r.conv_gflops, 3);
  j["conv_share_of_update"] = engine::decimals(r.conv_share_of_update, 3);
  j["sgemm_gflops"] = engine::decimals(r.sgemm_gflops, 3);
  j["conv_fraction_of_sgemm"] = engine::decimals(r.conv_fraction_of_sgemm, 3);
  return engine::json_text(j);
}

}  // namespace nets
