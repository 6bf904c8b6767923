// The DQN learner: Double DQN with a Polyak target network over nets::Model, MSE TD loss,
// Adam, global gradient-norm clipping, replay buffer + self-imitation buffer sampling 7:1, and the
// agent's auxiliary loss (LOAD object model or OCN).
//
//   agent::Learner L(net_cfg, agent::agent_spec(agent::AgentId::Load), agent::LearnerConfig{},
//                    /*seed=*/1);                            // every buffer allocated here
//   int a = agent::act(L, frame, epsilon, explore_rng);     // epsilon-greedy, masked argmax
//   kitchen::Action act = agent::decode_action(a);
//   agent::UpdateStats st = agent::update(L, main, sil);  // one gradient step, no heap
//
// Action indices: 0..7 navigation (kitchen::ActionType order), then 8 + 8*k + j is
// interaction j (Pickup..Fill) on object k of the frame; indices of absent objects are
// never chosen (masked in the argmax, the max and the random draw).
#pragma once

#include <cstdint>
#include <limits>
#include <memory>

#include "agent/agents.h"
#include "agent/memory.h"
#include "engine/rng.h"
#include "kitchen/action.h"
#include "nets/cobra.h"
#include "nets/models.h"
#include "nets/object_model.h"

namespace agent {

struct LearnerConfig {
  float gamma = 0.99f;          // paper appendix table
  float tau = 0.00067f;         // target smoothing coefficient
  float clip = 0.076f;          // max gradient norm (over all trained parameters)
  int batch = 50;               // batch size
  float sil_fraction = 0.125f;  // regular:SIL = 7:1, drawn per sample
  // Self-imitation as in the paper's reference (Oh et al. 2018): for a sample from the SIL
  // buffer the TD target is max(y, G), G the discounted return to the episode's success - a
  // return the agent achieved, so a lower bound of Q*(s, a). Off: the SIL buffer only feeds
  // batches (the paper's text). docs/agent.md "Self-imitation".
  bool sil_return_bound = false;
  // Every TD target clamped into [target_min, target_max] (set_td_target_bounds: the
  // returns the reward structure allows). Infinite: no bound, the paper's.
  float target_min = -std::numeric_limits<float>::infinity();
  float target_max = std::numeric_limits<float>::infinity();
  // Added to the output biases of both Q heads at initialization (paper silent; 0 = the
  // standard init). -step_penalty / (1 - gamma) = -4 starts every action at the value of
  // never finishing, docs/agent.md "Initial Q values".
  float q_init = 0.0f;
  nets::AdamConfig adam;          // lr 1.8e-5
  nets::ObjectModelConfig model;  // LOAD head: d_a, hidden, K = 20, tau 8.75e-5, m = 85
  float model_beta = 1e-3f;       // beta^model
  float ocn_temperature = 5e-5f;  // OCN tau
  float ocn_beta = 0.0047f;       // beta^ocn
  float ocn_cap = 85.0f;          // same logit upper bound as the object model (paper silent)
  nets::CapMode ocn_cap_mode = nets::CapMode::kSoft;  // as the object model's
  nets::CobraConfig cobra;     // beta^kl = 26; decoder widths follow the preset
  float cobra_beta = 0.0032f;  // beta^cobra
};

// The learner's sizes for a preset (d_a and f_model hidden follow the preset's widths).
LearnerConfig learner_config_for(const nets::ModelConfig& net);

// Bounds c's TD targets by the returns a kitchen's rewards allow: at most success_reward -
// step_penalty (the task done on this step), at least -step_penalty / (1 - gamma) (never
// done; a time limit bootstraps, so that is the fixed point). docs/agent.md "Learning".
void set_td_target_bounds(LearnerConfig& c, float step_penalty, float success_reward);

struct UpdateStats {
  float td_loss = 0;      // mean (Q(s,a) - y)^2 over the batch
  float aux_loss = 0;     // unscaled auxiliary loss (0 without one)
  float aux_capped = 0;   // LOAD head: share of its logits on the cap's flat part (no gradient)
  float grad_norm = 0;    // total norm before clipping
  float q_mean = 0;       // mean Q(s,a)
  int from_sil = 0;       // samples drawn from the SIL buffer
  int bound_lifts = 0;    // ... whose TD target the return bound raised (sil_return_bound)
  int target_clamps = 0;  // samples whose TD target was outside [target_min, target_max]
};

// Float batch of frames in the network's input layout. Written only by stage_frame, which
// keeps the object rows at or past a row's count zero (it clears only the slots it vacates).
struct StagedBatch {
  float* ego = nullptr;      // [B, S*S]
  float* loc = nullptr;      // [B, 6]
  float* objects = nullptr;  // [B, N, obj_floats] (patches or oracle features)
  float* mask = nullptr;     // [B, N]
  int* count = nullptr;      // [B]
};

// The observation contract between the kitchen and the network (kitchen/observation_contract.h).
// Every Learner checks its network's frame-independent widths at construction: location
// floats (kLocFloats), oracle features (kOracleFloats) and a category one-hot that holds
// every object type. Throws std::invalid_argument naming the field that disagrees.
void check_network_inputs(const nets::ModelConfig& net);
// The same, and the network's shapes against the frames it will be fed (a run checks its
// network against its environment's memory layout): ego side, object slots, patch side.
void check_observation_contract(const nets::ModelConfig& net, const MemoryLayout& frames);

class Learner {
 public:
  Learner(const nets::ModelConfig& net, const AgentSpec& spec, const LearnerConfig& cfg,
          std::uint64_t seed);
  Learner(const Learner&) = delete;
  Learner& operator=(const Learner&) = delete;

  AgentSpec spec;
  LearnerConfig cfg;
  nets::Model online;
  nets::Model target;
  nets::AdamState adam;
  std::unique_ptr<nets::ObjectModel> head;  // object model (load, load-noattn) or null
  nets::AdamState head_adam;
  std::unique_ptr<nets::CobraHead> cobra;  // COBRA object model (cobra) or null
  nets::AdamState cobra_adam;
  engine::Rng rng;  // batch sampling and negatives
  std::uint64_t updates = 0;

  arena::Arena mem;  // staging and gradient buffers, sized at construction
  StagedBatch s, s2;
  float *dq_int = nullptr, *dq_nav = nullptr, *y = nullptr, *rew = nullptr;
  float* bound = nullptr;  // per sample: the SIL return bound, -inf when none
  float *z_next = nullptr, *dz = nullptr, *dattn = nullptr;
  std::uint8_t *type = nullptr, *tgt = nullptr, *term = nullptr;
  int *best_next = nullptr, *chosen = nullptr, *int_action = nullptr;
  int obj_floats = 0;
};

inline int num_actions(int count) {
  return kitchen::kNumNavActions + kitchen::kNumInteractions * count;
}
kitchen::Action decode_action(int a);
int encode_action(kitchen::Action a);

// How an epsilon draw picks its action; the paper says only "Training epsilon annealing
// [1, .1]". kUniform: uniform over the num_actions(visible) actions, so with n objects
// listed a draw navigates with probability 1 / (1 + n). kTypeFirst: one of the 16 action
// types uniformly, then a listed target for an interaction (a navigation draw when
// nothing is listed), so navigation is half the draws whatever n is.
// docs/task_difficulty.md "The exploration draw".
enum class RandomDraw : std::uint8_t { kUniform = 0, kTypeFirst = 1 };
int random_action(RandomDraw draw, int visible, engine::Rng& rng);

// Writes a frame into row b of a staged batch (pixels / 255, absent objects zero).
void stage_frame(const Learner& L, const FrameView& f, StagedBatch& out, int b);
// Greedy action of the online network on one frame (masked argmax; ties -> lowest index).
int greedy_action(Learner& L, const FrameView& f);
// The online network's Q values on one frame, in action-index order (8 navigation, then
// 8 interactions per present object): writes num_actions(count) floats to q, returns count.
int q_values(Learner& L, const FrameView& f, float* q);

// One epsilon-greedy choice: the action, whether it came from the random branch, and
// (when q is given) the frame's Q values as q_values writes them. With q == nullptr the
// forward pass runs only for a greedy choice; either way the rng draws are the same, so
// a caller that asks for the values plays exactly the actions of one that does not.
struct Choice {
  int action = 0;
  bool random = false;
  int visible = 0;  // objects of the frame that actions can target
};
Choice choose(Learner& L, const FrameView& f, float epsilon, engine::Rng& rng, float* q);
// Epsilon-greedy: a uniform valid action with probability epsilon, else greedy.
inline int act(Learner& L, const FrameView& f, float epsilon, engine::Rng& rng) {
  return choose(L, f, epsilon, rng, nullptr).action;
}
// One gradient step on a batch drawn from main and sil (needs main.valid + sil.valid > 0).
UpdateStats update(Learner& L, const ExperienceMemory& main, const ExperienceMemory& sil);

// Runs the learner's products on pool (not owned; nullptr: the calling thread). The
// results are bit-identical for any thread count (docs/nets.md "Threads").
void set_pool(Learner& L, nets::ThreadPool* pool);

// Hash of everything the learner will compute with: weights, moments, target, head, rng.
std::uint64_t learner_hash(const Learner& L);
std::uint64_t weights_hash(const Learner& L);  // online + target (+ head) weights

// Its checkpoint bytes: learner_save / learner_load (agent/learner_checkpoint.h).

}  // namespace agent
