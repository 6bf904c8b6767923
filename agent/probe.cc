// The linear probe over frozen object codes (see probe.h).
#include "agent/probe.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <utility>

#include "agent/agents.h"
#include "agent/run_checkpoint.h"
#include "agent/serialize.h"
#include "engine/detmath.h"
#include "engine/fingerprint.h"
#include "engine/json.h"

namespace agent {

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

std::uint8_t label_bit(int set, const ObjectSample& o, int col) {
  switch (set) {
    case kCategory:
      return o.category == col ? 1 : 0;
    case kProperties:
      return (o.props >> col) & 1u;
    default:
      return (o.contain >> col) & 1u;
  }
}

}  // namespace

const char* feature_set_name(int set) {
  static const char* const kNames[kNumFeatureSets] = {"Category", "Object-Properties",
                                                      "Containment"};
  return set >= 0 && set < kNumFeatureSets ? kNames[set] : "?";
}

int feature_set_columns(int set) {
  static const int kColumns[kNumFeatureSets] = {kNumCategories, kNumProperties, kNumContainment};
  return set >= 0 && set < kNumFeatureSets ? kColumns[set] : 0;
}

std::vector<std::uint8_t> label_matrix(int set, const std::vector<ObjectSample>& objects,
                                       const std::vector<int>& index) {
  const int C = feature_set_columns(set);
  std::vector<std::uint8_t> y(index.size() * static_cast<std::size_t>(C));
  for (std::size_t r = 0; r < index.size(); ++r)
    for (int c = 0; c < C; ++c) y[r * C + c] = label_bit(set, objects[index[r]], c);
  return y;
}

void probe_init(LinearProbe& p, int set, int rows, int in, const ProbeConfig& c, engine::Rng& rng,
                const std::vector<ObjectSample>& objects, const std::vector<int>& index) {
  p.set = set;
  p.rows = rows;
  p.in = in;
  p.out = feature_set_columns(set);
  p.fc = nets::make_linear(p.params, in, p.out, feature_set_name(set));
  nets::finalize(p.params);
  nets::init(p.params, p.fc, rng);
  p.adam = nets::AdamState{};
  p.adam_cfg.lr = c.lr;
  const std::size_t n = static_cast<std::size_t>(rows) * p.out;
  p.logits.assign(n, 0.0f);
  p.dlogits.assign(n, 0.0f);
  p.target.assign(n, 0.0f);
  const std::vector<std::uint8_t> y = label_matrix(set, objects, index);
  for (std::size_t i = 0; i < n; ++i) p.target[i] = static_cast<float>(y[i]);
}

double probe_epoch(LinearProbe& p, const float* x) {
  nets::forward(p.params, p.fc, x, p.rows, p.logits.data());
  const int R = p.rows, C = p.out;
  double loss = 0;
  if (p.set == kCategory) {
    // softmax cross-entropy, mean over rows
    const float inv = 1.0f / static_cast<float>(R);
    for (int r = 0; r < R; ++r) {
      const float* l = &p.logits[static_cast<std::size_t>(r) * C];
      const float* t = &p.target[static_cast<std::size_t>(r) * C];
      float* g = &p.dlogits[static_cast<std::size_t>(r) * C];
      float mx = l[0];
      for (int c = 1; c < C; ++c) mx = std::max(mx, l[c]);
      double sum = 0;
      for (int c = 0; c < C; ++c) {
        g[c] = engine::detmath::expf(l[c] - mx);
        sum += g[c];
      }
      const double lse = static_cast<double>(mx) + engine::detmath::log(sum);
      const float isum = static_cast<float>(1.0 / sum);
      for (int c = 0; c < C; ++c) {
        if (t[c] > 0.5f) loss += lse - l[c];
        g[c] = (g[c] * isum - t[c]) * inv;
      }
    }
    loss /= R;
  } else {
    // sigmoid cross-entropy, mean over rows x columns
    const std::size_t n = static_cast<std::size_t>(R) * C;
    const float inv = 1.0f / static_cast<float>(n);
    for (std::size_t i = 0; i < n; ++i) {
      const float l = p.logits[i], t = p.target[i];
      const double a = std::fabs(static_cast<double>(l));
      loss += std::max(static_cast<double>(l), 0.0) - static_cast<double>(t) * l +
              engine::detmath::log(1.0 + engine::detmath::exp(-a));
      p.dlogits[i] = (engine::detmath::sigmoidf(l) - t) * inv;
    }
    loss /= static_cast<double>(n);
  }
  nets::zero_grad(p.params);
  nets::backward(p.params, p.fc, x, p.dlogits.data(), R, nullptr, false);
  nets::adam_step(p.params, p.adam, p.adam_cfg);
  return loss;
}

void probe_scores(LinearProbe& p, const float* x, int rows, float* scores) {
  nets::forward(p.params, p.fc, x, rows, scores);
  if (p.set != kCategory) return;
  const int C = p.out;
  for (int r = 0; r < rows; ++r) {
    float* l = scores + static_cast<std::size_t>(r) * C;
    float mx = l[0];
    for (int c = 1; c < C; ++c) mx = std::max(mx, l[c]);
    double sum = 0;
    for (int c = 0; c < C; ++c) sum += engine::detmath::expf(l[c] - mx);
    const float lse = mx + static_cast<float>(engine::detmath::log(sum));
    for (int c = 0; c < C; ++c) l[c] -= lse;
  }
}

std::vector<float> encode_dataset(nets::Model& encoder, const Dataset& ds) {
  if (encoder.cfg.objects != nets::ObjectInput::kPixels)
    throw std::invalid_argument("probe: the encoder must read pixels (not an oracle agent)");
  if (encoder.cfg.patch != ds.patch_size)
    throw std::invalid_argument("probe: encoder patch " + std::to_string(encoder.cfg.patch) +
                                " != dataset patch " + std::to_string(ds.patch_size));
  const int B = encoder.cfg.max_batch, rows = B * encoder.cfg.max_objects, d = encoder.d_o;
  const std::size_t pp = static_cast<std::size_t>(ds.patch_size) * ds.patch_size;
  const std::size_t n = ds.objects.size();
  std::vector<float> in(static_cast<std::size_t>(rows) * pp),
      out(static_cast<std::size_t>(rows) * d);
  std::vector<float> z(n * d);
  constexpr float k255 = 1.0f / 255.0f;  // as the learner stages patches
  for (std::size_t first = 0; first < n; first += rows) {
    const std::size_t m = std::min<std::size_t>(rows, n - first);
    std::fill(in.begin(), in.end(), 0.0f);
    for (std::size_t r = 0; r < m; ++r) {
      const std::uint8_t* p = patch(ds, first + r);
      for (std::size_t i = 0; i < pp; ++i) in[r * pp + i] = static_cast<float>(p[i]) * k255;
    }
    nets::encode_objects(encoder, in.data(), /*mask=*/nullptr, B, out.data());
    std::copy(out.begin(), out.begin() + m * d, z.begin() + first * d);
  }
  return z;
}

void split_objects(const Dataset& ds, std::uint64_t seed, float train_fraction,
                   std::vector<int>* train, std::vector<int>* test) {
  const int F = static_cast<int>(ds.frames.size());
  std::vector<int> order(static_cast<std::size_t>(F));
  for (int i = 0; i < F; ++i) order[i] = i;
  engine::Rng rng = engine::Rng::from_seed(seed, /*stream=*/0x53504C4954ull);  // "SPLIT"
  for (int i = F - 1; i > 0; --i)                                              // Fisher-Yates
    std::swap(order[i], order[rng.below(static_cast<std::uint32_t>(i + 1))]);
  const int n_train = static_cast<int>(static_cast<double>(F) * train_fraction + 0.5);
  std::vector<std::uint8_t> is_train(static_cast<std::size_t>(F), 0);
  for (int i = 0; i < n_train; ++i) is_train[order[i]] = 1;
  train->clear();
  test->clear();
  for (int f = 0; f < F; ++f)  // object order = dataset order within each split
    for (int k = 0; k < ds.frames[f].num_objects; ++k)
      (is_train[f] ? train : test)->push_back(static_cast<int>(ds.frames[f].first_object) + k);
}

ProbeResult run_probe_on_codes(const std::vector<float>& z, int d, const Dataset& ds,
                               const ProbeConfig& c) {
  if (c.epochs < 0) throw std::invalid_argument("probe: epochs must be >= 0");
  if (!(c.train_fraction > 0.0f && c.train_fraction < 1.0f))
    throw std::invalid_argument("probe: train fraction must be in (0, 1)");
  if (z.size() != ds.objects.size() * static_cast<std::size_t>(d))
    throw std::invalid_argument("probe: codes do not match the dataset");
  ProbeResult res;
  res.d_o = d;
  res.epochs = c.epochs;
  std::vector<int> train, test;
  split_objects(ds, c.seed, c.train_fraction, &train, &test);
  if (train.empty() || test.empty())
    throw std::invalid_argument("probe: the dataset is too small for a train/test split");
  res.train_objects = static_cast<int>(train.size());
  res.test_objects = static_cast<int>(test.size());
  // standardize with the training split's statistics (an affine map: still a linear probe)
  std::vector<double> mean(static_cast<std::size_t>(d), 0.0), sd(static_cast<std::size_t>(d), 0.0);
  for (int i : train)
    for (int j = 0; j < d; ++j) mean[j] += z[static_cast<std::size_t>(i) * d + j];
  for (int j = 0; j < d; ++j) mean[j] /= static_cast<double>(train.size());
  for (int i : train)
    for (int j = 0; j < d; ++j) {
      const double v = z[static_cast<std::size_t>(i) * d + j] - mean[j];
      sd[j] += v * v;
    }
  for (int j = 0; j < d; ++j) {
    sd[j] = std::sqrt(sd[j] / static_cast<double>(train.size()));
    if (sd[j] < 1e-8) sd[j] = 1.0;  // a constant code dimension carries nothing; keep it 0
  }
  const auto gather = [&](const std::vector<int>& idx) {
    std::vector<float> x(idx.size() * static_cast<std::size_t>(d));
    for (std::size_t r = 0; r < idx.size(); ++r)
      for (int j = 0; j < d; ++j)
        x[r * d + j] =
            static_cast<float>((z[static_cast<std::size_t>(idx[r]) * d + j] - mean[j]) / sd[j]);
    return x;
  };
  const std::vector<float> xtr = gather(train), xte = gather(test);
  const auto t0 = std::chrono::steady_clock::now();
  for (int set = 0; set < kNumFeatureSets; ++set) {
    engine::Rng rng = engine::Rng::from_seed(c.seed, /*stream=*/100 + set);
    LinearProbe p;
    probe_init(p, set, res.train_objects, d, c, rng, ds.objects, train);
    double loss = 0;
    for (int e = 0; e < c.epochs; ++e) loss = probe_epoch(p, xtr.data());
    FeatureSetResult& out = res.sets[set];
    out.final_loss = loss;
    const int C = p.out;
    std::vector<float> scores(test.size() * static_cast<std::size_t>(C));
    probe_scores(p, xte.data(), res.test_objects, scores.data());
    const std::vector<std::uint8_t> y = label_matrix(set, ds.objects, test);
    out.per_class.assign(static_cast<std::size_t>(C), -1.0);
    out.test = mean_average_precision(scores.data(), y.data(), res.test_objects, C,
                                      EmptyColumns::kSkip, out.per_class.data());
  }
  res.train_seconds = seconds_since(t0);
  return res;
}

ProbeResult run_probe(nets::Model& encoder, const Dataset& ds, const ProbeConfig& c) {
  const auto t0 = std::chrono::steady_clock::now();
  const std::vector<float> z = encode_dataset(encoder, ds);
  const double enc = seconds_since(t0);
  ProbeResult r = run_probe_on_codes(z, encoder.d_o, ds, c);
  r.encode_seconds = enc;
  return r;
}

LoadedEncoder load_checkpoint_encoder(const std::string& path) {
  CheckpointLearner c = read_checkpoint_learner(path);
  LoadedEncoder out;
  out.learner = std::move(c.learner);
  out.agent = c.cfg.agent;
  out.task = c.cfg.task;
  out.preset = c.cfg.preset;
  out.layout = c.cfg.layout;
  return out;
}

namespace {

std::string fmt(const char* f, double a, double b) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, a, b);
  return buf;
}

}  // namespace

std::string probe_table(const std::vector<ProbeResult>& results,
                        const std::vector<std::string>& names) {
  char head[40];
  std::snprintf(head, sizeof head, "%-24s", "encoder");
  std::string s = head;
  for (int set = 0; set < kNumFeatureSets; ++set) {
    char b[40];
    std::snprintf(b, sizeof b, " %20s", feature_set_name(set));
    s += b;
  }
  s += "\n";
  const auto row = [&](const std::string& name, const MeanAp* v) {
    char b[40];
    std::snprintf(b, sizeof b, "%-24s", name.c_str());
    s += b;
    for (int set = 0; set < kNumFeatureSets; ++set)
      s += fmt(" %13.1f ± %4.1f", 100.0 * v[set].map, 100.0 * v[set].se);
    s += "\n";
  };
  for (std::size_t i = 0; i < results.size(); ++i) {
    MeanAp v[kNumFeatureSets];
    for (int set = 0; set < kNumFeatureSets; ++set) v[set] = results[i].sets[set].test;
    row(i < names.size() ? names[i] : "encoder", v);
  }
  if (results.size() > 1) {  // mean and s.e. across encoders, as the paper across 8 tasks
    MeanAp v[kNumFeatureSets];
    for (int set = 0; set < kNumFeatureSets; ++set) {
      std::vector<double> m;
      for (const ProbeResult& r : results) m.push_back(r.sets[set].test.map);
      v[set] = mean_and_se(m.data(), static_cast<int>(m.size()));
    }
    row("mean over encoders", v);
  }
  s += "mAP (%) on the test split; ± is the s.e. over classes per encoder, over encoders in the "
       "mean row\n";
  return s;
}

std::string probe_json(const std::vector<ProbeResult>& results,
                       const std::vector<std::string>& names) {
  engine::Json encoders = engine::Json::array();
  for (std::size_t i = 0; i < results.size(); ++i) {
    const ProbeResult& r = results[i];
    engine::Json e;
    e["encoder"] = i < names.size() ? names[i] : std::string("encoder");
    e["train_objects"] = r.train_objects;
    e["test_objects"] = r.test_objects;
    e["d_o"] = r.d_o;
    e["epochs"] = r.epochs;
    e["encode_seconds"] = engine::decimals(r.encode_seconds, 3);
    e["train_seconds"] = engine::decimals(r.train_seconds, 3);
    for (int set = 0; set < kNumFeatureSets; ++set) {
      const FeatureSetResult& f = r.sets[set];
      engine::Json& fs = e[feature_set_name(set)];
      fs["map"] = engine::decimals(f.test.map, 6);  // NaN (no scored class): null
      fs["se"] = engine::decimals(f.test.se, 6);
      fs["columns"] = f.test.columns;
      fs["final_loss"] = engine::significant(f.final_loss, 6);
      engine::Json per_class = engine::Json::array();
      for (double ap : f.per_class) per_class.push_back(engine::decimals(ap, 6));
      fs["per_class"] = per_class;
    }
    encoders.push_back(e);
  }
  engine::Json j;
  j["probe"] = encoders;
  return engine::json_text(j, 2) + "\n";
}

}  // namespace agent
