// Speed and allocation measurement of a full Attentive Object-DQN update, for
// `loadkit bench nets` and bench/nets_bench.cc.
//
//   nets::BenchOptions o;  o.preset = "compact";  o.updates = 10;
//   nets::BenchResult r = nets::run_update_bench(o);
//   std::string json = nets::to_json(r);
//
// An update is forward + backward (from a fixed dQ) + clip_grad_norm + Adam, at batch
// o.batch with o.objects object slots per state (o.present of them present, default all), inputs
// drawn once from a fixed seed. Timing uses std::chrono::steady_clock after one warm-up update.
#pragma once

#include <cstdint>
#include <string>

#include "nets/models.h"

namespace nets {

struct BenchOptions {
  std::string preset = "paper";
  Variant variant = Variant::kAttention;
  int batch = 50;    // paper appendix: batch size 50
  int objects = 20;  // paper: up to 20 objects per frame
  int present = -1;  // objects present per state (mask); -1: all of them
  int updates = 5;
  bool measure_sgemm = true;
  int threads = 1;  // a nets::ThreadPool of this many threads runs the products
};

struct BenchResult {
  std::string preset;
  int batch = 0, objects = 0, present = 0, updates = 0, threads = 1;
  std::uint64_t params = 0;
  double ms_per_update = 0, ms_forward = 0;  // wall clock
  double cpu_ms_per_update = 0;              // CPU time (of every thread of the process)
  double gflop_per_update = 0, gflops = 0;
  double allocs_per_update = 0;
  std::uint64_t scratch_high_water = 0, scratch_capacity = 0;
  // convolution layers alone (forward + backward at the model's shapes)
  double conv_ms_per_update = 0, conv_gflops = 0, conv_share_of_update = 0;
  double sgemm_gflops = 0;  // Eigen 1024^3 single-precision product, this core
  double conv_fraction_of_sgemm = 0;
};

BenchResult run_update_bench(const BenchOptions& o);
std::string to_json(const BenchResult& r);

}  // namespace nets
