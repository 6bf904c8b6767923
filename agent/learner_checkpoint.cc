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
}  // namespace

void learner_save(const Learner& L, Writer& w) {
  w.pod(nets::hash_config(L.online.cfg));
  save_params(L.online.params, w, true);
  save_params(L.target.params, w, false);
  w.pod(L.adam);
  w.pod(L.rng);
  w.pod(L.updates);
  w.pod(static_cast<std::uint8_t>(L.head != nullptr));
  if (L.head != nullptr) {
    save_params(L.head->params, w, true);
    w.pod(L.head_adam);
    w.pod(L.head->rng);
  }
  w.pod(static_cast<std::uint8_t>(L.cobra != nullptr));
  if (L.cobra != nullptr) {
    save_params(L.cobra->params, w, true);
    w.pod(L.cobra_adam);
    w.pod(L.cobra->rng);
  }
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
  std::uint8_t has_head = 0;
  r.pod(&has_head);
  if ((has_head != 0) != (L.head != nullptr))
    throw FormatError(r.path() + ": auxiliary head differs from this run's agent");
  if (L.head != nullptr) {
    load_params(L.head->params, r, true);
    r.pod(&L.head_adam);
    r.pod(&L.head->rng);
  }
  std::uint8_t has_cobra = 0;
  r.pod(&has_cobra);
  if ((has_cobra != 0) != (L.cobra != nullptr))
    throw FormatError(r.path() + ": COBRA head differs from this run's agent");
  if (L.cobra != nullptr) {
    load_params(L.cobra->params, r, true);
    r.pod(&L.cobra_adam);
    r.pod(&L.cobra->rng);
  }
}

}  // namespace agent
