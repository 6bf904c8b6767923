// `loadkit render`: writes what the agent sees as PNGs (frame, ego, patches contact sheet).
#include <sys/stat.h>

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <cstring>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "cli/commands.h"
#include "cli/png_write.h"
#include "engine/binary_io.h"
#include "kitchen/observation.h"
#include "kitchen/render.h"
#include "kitchen/step.h"

namespace cli {
namespace {

// "Name" or "Name:target"; separators: commas, whitespace. A readable file is read instead.
std::vector<kitchen::Action> parse_actions(const std::string& arg) {
  std::string text = arg;
  std::uint64_t size = 0;
  std::string err;
  if (engine::regular_file_size(arg, &size, &err)) {
    // an action list is a few KB; a capped read keeps a huge file from filling memory
    constexpr std::uint64_t kMaxActionFileBytes = 1u << 20;
    if (!engine::read_text_capped(arg, kMaxActionFileBytes, &text, &err)) throw Error(err);
  }
  for (char& c : text)
    if (c == ',' || c == ';') c = ' ';
  std::vector<kitchen::Action> out;
  std::istringstream in(text);
  std::string tok;
  while (in >> tok) {
    std::string name = tok, target = "0";
    const auto colon = tok.find(':');
    if (colon != std::string::npos) name = tok.substr(0, colon), target = tok.substr(colon + 1);
    int type = -1;
    for (int i = 0; i < kitchen::kNumActionTypes; ++i)
      if (name == kitchen::action_type_name(static_cast<std::uint8_t>(i))) type = i;
    if (type < 0) throw Error("unknown action '" + name + "' (e.g. MoveAhead, Pickup:0)");
    if (target.empty() || target.size() > 2 ||
        !std::all_of(target.begin(), target.end(), [](char c) { return std::isdigit(c); }))
      throw Error("bad target in '" + tok + "' (a visible-object index 0..19)");
    const int t = std::stoi(target);
    if (t >= kitchen::kMaxVisible) throw Error("target out of range in '" + tok + "'");
    out.push_back(kitchen::make_action(static_cast<kitchen::ActionType>(type), t));
  }
  return out;
}

// Distinct box colours, reused for the patch frames in the sheet.
const std::uint8_t kBoxColors[8][3] = {{255, 60, 60},  {60, 220, 60},  {70, 120, 255},
                                       {255, 220, 40}, {255, 60, 255}, {40, 230, 230},
                                       {255, 150, 40}, {255, 255, 255}};

void rect(std::vector<std::uint8_t>& img, int w, int h, int x0, int y0, int x1, int y1,
          const std::uint8_t* c) {
  auto put = [&](int x, int y) {
    if (x < 0 || y < 0 || x >= w || y >= h) return;
    std::memcpy(&img[3 * (static_cast<std::size_t>(y) * w + x)], c, 3);
  };
  for (int x = x0; x <= x1; ++x) put(x, y0), put(x, y1);
  for (int y = y0; y <= y1; ++y) put(x0, y), put(x1, y);
}

void run(const std::string& task_name, std::uint64_t seed, int spawn, const std::string& actions,
         const std::string& out_dir, int patch) {
  const kitchen::TaskId task = parse_task_or_throw(task_name);
  if (patch != 32 && patch != 64) throw Error("--patch must be 32 or 64");
  const std::vector<kitchen::Action> acts = parse_actions(actions);
  kitchen::KitchenConfig cfg;
  cfg.visibility = kitchen::Visibility::Rendered;
  auto m = std::make_unique<kitchen::Model>(kitchen::build_model(task, cfg));
  auto d = std::make_unique<kitchen::Data>();
  if (spawn >= 0) {
    if (spawn >= kitchen::kNumSpawns) throw Error("--spawn must be in 0..80");
    kitchen::reset_at_spawn(*m, *d, seed, spawn);
  } else {
    kitchen::reset(*m, *d, seed);
  }
  auto r = std::make_unique<kitchen::Renderer>();
  kitchen::renderer_init(*r, *m);
  auto obs = std::make_unique<kitchen::Observation>();
  kitchen::ObserveOptions opt;
  opt.patch_size = patch;
  kitchen::observe(*m, *d, *r, *obs, opt);
  for (const kitchen::Action& a : acts) {
    const kitchen::StepResult res = kitchen::step(*m, *d, a);
    std::printf("%-12s target %d: %s\n", kitchen::action_type_name(a.type), a.target,
                res.action_ok ? "ok" : kitchen::failure_name(res.failure));
    kitchen::observe(*m, *d, *r, *obs, opt);
  }
  struct stat sb;
  if (stat(out_dir.c_str(), &sb) != 0 && mkdir(out_dir.c_str(), 0755) != 0)
    throw Error("cannot create directory " + out_dir);
  const int S = kitchen::kImageSize;
  std::vector<std::uint8_t> rgb(3 * S * S);
  kitchen::render(*m, *d, *r, rgb.data());
  write_png(out_dir + "/frame.png", rgb.data(), S, S, 3);
  write_png(out_dir + "/ego.png", obs->ego, kitchen::kEgoSize, kitchen::kEgoSize, 1);
  // contact sheet: the frame with boxes on the left, patches (scaled to 64) on the right
  const int cell = 68, cols = 5, rows = 4;
  const int W = S + 8 + cols * cell, H = S > rows * cell ? S : rows * cell;
  std::vector<std::uint8_t> sheet(3 * static_cast<std::size_t>(W) * H, 32);
  for (int y = 0; y < S; ++y) std::memcpy(&sheet[3 * (y * W)], &rgb[3 * y * S], 3 * S);
  for (int k = 0; k < obs->num_visible; ++k) {
    const std::uint8_t* c = kBoxColors[k % 8];
    const kitchen::Box& b = obs->box[k];
    rect(sheet, W, H, b.x0, b.y0, b.x1 - 1, b.y1 - 1, c);
    const int cx = S + 8 + (k % cols) * cell, cy = (k / cols) * cell;
    const int ps = obs->patch_size, scale = 64 / ps;
    for (int y = 0; y < 64; ++y)
      for (int x = 0; x < 64; ++x) {
        const std::uint8_t g = obs->patches[k][(y / scale) * ps + x / scale];
        std::uint8_t* p = &sheet[3 * (static_cast<std::size_t>(cy + 2 + y) * W + cx + 2 + x)];
        p[0] = p[1] = p[2] = g;
      }
    rect(sheet, W, H, cx + 1, cy + 1, cx + 66, cy + 66, c);
  }
  write_png(out_dir + "/patches.png", sheet.data(), W, H, 3);
  std::printf("wrote %s/{frame,ego,patches}.png: %d visible:", out_dir.c_str(), obs->num_visible);
  for (int k = 0; k < obs->num_visible; ++k)
    std::printf(" %s(%u px)", kitchen::type_name(m->objects[obs->ids[k]].type), obs->pixels[k]);
  std::printf("\n");
}

}  // namespace

void add_render_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("render", "Write the agent's view as PNGs (frame, ego, patches)");
  auto task = std::make_shared<std::string>();
  auto out = std::make_shared<std::string>();
  auto actions = std::make_shared<std::string>();
  auto seed = std::make_shared<std::uint64_t>(0);
  auto spawn = std::make_shared<int>(-1);
  auto patch = std::make_shared<int>(32);
  cmd->add_option("--task", *task, "Task slug, e.g. cook-potato")->required();
  cmd->add_option("--seed", *seed, "Episode seed (chooses the spawn)");
  cmd->add_option("--spawn", *spawn, "Spawn index 0..80 instead of the seeded one")
      ->check(integer(0, kitchen::kNumSpawns - 1));
  cmd->add_option("--actions", *actions,
                  "Actions to take first: a file or a list "
                  "'MoveAhead,RotateLeft,Pickup:0'");
  cmd->add_option("--patch", *patch, "Patch size, 32 or 64")->check(one_of({32, 64}));
  cmd->add_option("--out", *out, "Output directory")->required()->check(non_empty());
  cmd->callback([=] { run(*task, *seed, *spawn, *actions, *out, *patch); });
}

}  // namespace cli
