// Episode views: every step of a kitchen episode as `loadkit view` shows it in a browser
// (agent/viewer_html.h writes the page; docs/viewer.md).
//
//   agent::ViewImages images(cli::encode_png);          // deduplicated, encoded images
//   agent::ViewRange range{1, 500};                       // steps kept (1-based, inclusive)
//   agent::ViewRun a = agent::view_trace(images, trace, range);
//   agent::ViewRun b = agent::view_logged_episode(images, header, episode, &agent, range);
//   agent::ViewRun c = agent::view_checkpoint_episode(images, agent, seed, 500, 0.0f, range);
//   agent::ViewDoc doc{"title", {a}, images.take()};
//   std::string html = agent::viewer_html(doc);
//
// A step k is the frame the agent acted on (the state after step k-1, with each visible
// object's box, label and patch, and the ego frame), action k and what it did: reward,
// success, the failure, the state changes it caused (kitchen/state_changes.h), and the
// frame after it. With a checkpoint, the network's outputs on the frame acted on: Q values
// (the best kTopQ), attention over the objects (the context query's weights, eq. 3), epsilon
// and whether the action was an epsilon draw, and for `load` the object model's predicted
// next-step encodings against the objects actually seen next (eqs. 4-6).
// Identical images (an unchanged frame, a patch seen again) are stored once.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "agent/episode_log.h"
#include "agent/policy.h"
#include "kitchen/observation.h"
#include "kitchen/state_changes.h"
#include "kitchen/trace.h"

namespace agent {

// Q values shown per step: enough to see what the chosen action beat.
inline constexpr int kTopQ = 8;

// Encodes pixels (channels 1 gray or 3 RGB, row-major) as an image file (PNG).
using ImageEncoder = std::string (*)(const std::uint8_t* pixels, int width, int height,
                                     int channels);

class ViewImages {
 public:
  explicit ViewImages(ImageEncoder encode) : encode_(encode) {}
  // Index of the image with these pixels (encoded on first sight).
  int add(const std::uint8_t* pixels, int width, int height, int channels);
  std::vector<std::string> take() { return std::move(encoded_); }
  int count() const { return static_cast<int>(encoded_.size()); }
  std::uint64_t bytes() const { return bytes_; }

 private:
  ImageEncoder encode_;
  std::map<std::uint64_t, int> index_;  // pixel hash -> image
  std::vector<std::string> encoded_;
  std::uint64_t bytes_ = 0;
};

struct ViewObject {
  std::string label;             // "Bread_1" (kitchen::object_label)
  kitchen::Box box;              // in the 300x300 frame
  int patch = -1;                // image index
  float attention = -1.0f;       // context attention weight (-1: none)
  float similarity = -2.0f;      // cosine of the predicted next encoding with the next-step
                                 // encoding eq. 4 labels it with (-2: none)
  bool predicted_label = false;  // the prediction is nearest to that label among the next
                                 // step's objects
};

struct ViewQ {
  std::string action;  // "Pickup Bread_1", "MoveAhead"
  float q = 0.0f;
};

struct ViewNet {
  bool present = false;
  float epsilon = 0.0f;
  int random = -1;      // 1: an epsilon draw, 0: greedy, -1: not known (logged episode)
  bool greedy = false;  // the action is this checkpoint's greedy choice
  float q_action = 0.0f;
  std::vector<ViewQ> top;   // best kTopQ, highest first; then the best navigation action
                            // when interactions fill those
  bool attention = false;   // ViewObject::attention set
  bool similarity = false;  // ViewObject::similarity set (an interaction of `load`)
};

struct ViewStep {
  int step = 0;                // 1-based index of the action in its source
  bool reset = false;          // the episode restarted (new seed) before this action
  std::string action, target;  // "Pickup", "Bread_1" ("" for navigation)
  bool ok = false;
  std::string failure;  // "" when ok
  float reward = 0.0f;
  bool success = false, done = false;
  std::vector<kitchen::StateChange> changes;
  int frame = -1, ego = -1, frame_after = -1;  // image indices
  std::vector<ViewObject> objects;             // the frame's visible objects, d.visible order
  ViewNet net;
  std::string hash;  // data + observation hash after the step (runs are compared on it)
};

struct ViewRun {
  std::string title;  // "trace a.trace: cook-potato seed 3, random policy"
  std::string task;   // task slug
  float step_penalty = 0.0f;
  int total_steps = 0;       // steps in the source (the view may keep fewer)
  std::string initial_hash;  // after the first reset (step 0)
  std::vector<ViewStep> steps;
};

struct ViewDoc {
  std::string title;
  std::vector<ViewRun> runs;  // one, or two aligned by step (a diff)
  std::vector<std::string> images;
  // a diff: kitchen::diff_traces' first differing step (0 = initial state, -1 = none), the
  // first differing Data field there, and its report
  int diverge_step = -1;
  std::string diverge_field, diverge_report;
};

// Steps kept: from..to (1-based, inclusive; to < 0: to the end).
struct ViewRange {
  int from = 1, to = -1;
  bool keeps(int step) const { return step >= from && (to < 0 || step <= to); }
};

// A recorded trace, re-executed (throws std::runtime_error when it does not replay).
ViewRun view_trace(ViewImages& images, const kitchen::Trace& t, const ViewRange& range);
// A logged training or evaluation episode of a run; with `agent` (the run's checkpoint)
// each step also shows the network's outputs on its frame.
ViewRun view_logged_episode(ViewImages& images, const EpisodeLogHeader& h, const LoggedEpisode& e,
                            CheckpointAgent* agent, const ViewRange& range);
// One episode of the checkpoint's policy: the episode `loadkit explain` plays.
ViewRun view_checkpoint_episode(ViewImages& images, CheckpointAgent& agent, std::uint64_t seed,
                                int max_steps, float epsilon, const ViewRange& range);

}  // namespace agent
