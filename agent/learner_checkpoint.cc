// A learner's section of a run checkpoint (see learner_checkpoint.h).
#include "agent/learner_checkpoint.h"

#include <cstdint>
#include <cstring>

#include "agent/serialize.h"

namespace agent {

namespace {
void save_params(const nets::Params& p, Writer& w, bool moments) {
  w.pod(static_cast<std::uint64_t>(p.total));
  w.bytes(p.w, p.total * sizeof(float));
  if (moments) {
    w.bytes(p.m, p.total * sizeof(float));
    w.bytes(p.v, p.total * sizeof(float));
  }
}
void load_params(nets::Params& p, Reader& r, bool moments) {
  std::uint64_t total = 0;
  r.pod(&total);
  if (total != p.total) throw FormatError(r.path() + ": parameter count differs from the model");
  r.bytes(p.w, p.total * sizeof(float));
  if (moments) {
    r.bytes(p.m, p.total * sizeof(float));
    r.bytes(p.v, p.total * sizeof(float));
  }
  std::memset(p.g, 0, p.total * sizeof(float));
}
// An auxiliary head (object model or COBRA; null when the agent has none): a presence
// byte, then its parameters with moments, its Adam state and its RNG.
template <class Head>
void save_aux(const Head* head, const nets::AdamState& adam, Writer& w) {
  w.pod(static_cast<std::uint8_t>(head != nullptr));
  if (head == nullptr) return;
  save_params(head->params, w, true);
  w.pod(adam);
  w.pod(head->rng);
}
template <class Head>
void load_aux(Head* head, nets::AdamState& adam, Reader& r, const char* what) {
  std::uint8_t present = 0;
  r.pod(&present);
  if ((present != 0) != (head != nullptr))
    throw FormatError(r.path() + ": " + what + " differs from this run's agent");
  if (head == nullptr) return;
  load_params(head->params, r, true);
  r.pod(&adam);
  r.pod(&head->rng);
}
}  // namespace

void learner_save(const Learner& L, Writer& w) {
  w.pod(nets::hash_config(L.online.cfg));
  save_params(L.online.params, w, true);
  save_params(L.target.params, w, false);
  w.pod(L.adam);
  w.pod(L.rng);
  w.pod(L.updates);
  save_aux(L.head.get(), L.head_adam, w);
  save_aux(L.cobra.get(), L.cobra_adam, w);
}

void learner_load(Learner& L, Reader& r) {
  std::uint64_t cfg_hash = 0;
  r.pod(&cfg_hash);
  if (cfg_hash != nets::hash_config(L.online.cfg))
    throw FormatError(r.path() + ": network configuration differs from this run's");
  load_params(L.online.params, r, true);
  load_params(L.target.params, r, false);
  r.pod(&L.adam);
  r.pod(&L.rng);
  r.pod(&L.updates);
  load_aux(L.head.get(), L.head_adam, r, "auxiliary head");
  load_aux(L.cobra.get(), L.cobra_adam, r, "COBRA head");
}

}  // namespace agent
