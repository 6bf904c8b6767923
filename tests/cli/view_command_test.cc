// `loadkit view` in a real browser: pages written by the CLI are loaded in headless
// Chromium, and what the page's own script computed after loading (the JSON it writes into
// <pre id="summary">, read with --dump-dom) is checked: every step loaded, every image
// decoded, no script error, #step=N opens step N, the divergence the page finds is the step
// `loadkit diff` reports; a screenshot is not blank; any console message fails the test.
// Skipped, visibly, only where Chromium is not installed (scripts/setup.sh installs it).
#include <gtest/gtest.h>
#include <png.h>
#include <stdlib.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;

const std::string kLoadkit = std::string(LOADKIT_BINARY_DIR) + "/loadkit";

struct Command {
  int status = -1;
  std::string out;
};

// Runs a shell command; stdout captured, stderr to `err_file` (or the test's stderr).
Command run(const std::string& cmd, const std::string& err_file = "") {
  Command r;
  const std::string full = cmd + (err_file.empty() ? "" : " 2> '" + err_file + "'");
  FILE* p = popen(full.c_str(), "r");
  if (p == nullptr) return r;
  std::array<char, 4096> buf;
  std::size_t n;
  while ((n = std::fread(buf.data(), 1, buf.size(), p)) > 0) r.out.append(buf.data(), n);
  const int st = pclose(p);
  r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

std::string read_text(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

std::string chromium_path() {
  for (const char* p : {"/usr/bin/chromium", "/usr/bin/chromium-browser"})
    if (access(p, X_OK) == 0) return p;
  return "";
}

class ViewInBrowser : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = fs::temp_directory_path() / ("loadkit_view_test_" + std::to_string(getpid()));
    fs::create_directories(dir_);
    // a tiny load run: its checkpoint plays episodes, its log holds one whole 500-step
    // evaluation episode, its traces diverge where the two epsilons' draws first part
    const std::string d = dir_.string();
    setup_ =
        run("'" + kLoadkit + "' train --task fill-cup --agent load --preset tiny --seed 2 " +
            "--steps 120 --eval-every 120 --eval-frames 510 --learn-start 20 --update-every 2 " +
            "--replay 1024 --sil 1024 --out '" + d + "/run' --quiet > /dev/null && '" + kLoadkit +
            "' record --policy '" + d + "/run/checkpoint.bin' --seed 4 " +
            "--steps 60 --epsilon 0.1 --out '" + d + "/a.trace' > /dev/null && '" + kLoadkit +
            "' record --policy '" + d + "/run/checkpoint.bin' --seed 4 --steps 60 " +
            "--epsilon 0.25 --out '" + d + "/b.trace' > /dev/null && echo ok");
  }
  static void TearDownTestSuite() {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  void SetUp() override {
    chromium_ = chromium_path();
    if (chromium_.empty())
      GTEST_SKIP() << "SKIPPED: chromium is not installed (scripts/setup.sh installs it)";
    ASSERT_EQ(setup_.out, "ok\n") << "training the tiny run or recording its traces failed";
  }

  std::string path(const std::string& name) const { return (dir_ / name).string(); }

  // `loadkit view ARGS --out NAME`; returns the page's path.
  std::string view(const std::string& args, const std::string& name) {
    const Command r = run("'" + kLoadkit + "' view " + args + " --out '" + path(name) + "'");
    EXPECT_EQ(r.status, 0) << r.out;
    EXPECT_NE(r.out.find("wrote " + path(name)), std::string::npos) << r.out;
    return path(name);
  }

  // Chromium on file://page#fragment with `mode` (--dump-dom or --screenshot=...); fails
  // the test on any console message or uncaught error. Returns stdout.
  std::string chromium(const std::string& page, const std::string& fragment,
                       const std::string& mode) {
    char tmpl[] = "/tmp/loadkit_chromium_XXXXXX";
    const char* profile = mkdtemp(tmpl);
    EXPECT_NE(profile, nullptr);
    const std::string err = path("chromium.err");
    const Command r =
        run("timeout 120 '" + chromium_ +
                "' --headless --no-sandbox --disable-gpu --disable-quic --no-first-run "
                "--disable-background-networking --disable-component-update --disable-sync "
                "--enable-logging=stderr --v=0 --hide-scrollbars --window-size=1280,1000 "
                "--user-data-dir='" +
                profile + "' " + mode + " 'file://" + page + fragment + "'",
            err);
    std::error_code ec;
    fs::remove_all(profile, ec);
    EXPECT_EQ(r.status, 0) << read_text(err);
    std::istringstream lines(read_text(err));
    for (std::string line; std::getline(lines, line);)
      EXPECT_TRUE(line.find("CONSOLE") == std::string::npos &&
                  line.find("Uncaught") == std::string::npos)
          << "console message: " << line;
    return r.out;
  }

  // The page's summary, read from the DOM Chromium dumped after the load event.
  nlohmann::json summary(const std::string& page, const std::string& fragment = "") {
    const std::string dom = chromium(page, fragment, "--virtual-time-budget=10000 --dump-dom");
    const std::string open = "<pre id=\"summary\">";
    const std::size_t b = dom.find(open);
    const std::size_t e = dom.find("</pre>", b);
    if (b == std::string::npos || e == std::string::npos) {
      ADD_FAILURE() << "no summary in the dumped DOM";
      return nlohmann::json::object();
    }
    std::string text = dom.substr(b + open.size(), e - b - open.size());
    for (const auto& [from, to] : std::vector<std::pair<std::string, std::string>>{
             {"&lt;", "<"}, {"&gt;", ">"}, {"&quot;", "\""}, {"&amp;", "&"}})
      for (std::size_t at = text.find(from); at != std::string::npos; at = text.find(from, at))
        text.replace(at, from.size(), to);
    const nlohmann::json j = nlohmann::json::parse(text, nullptr, false);
    EXPECT_FALSE(j.is_discarded()) << text;
    return j.is_discarded() ? nlohmann::json::object() : j;
  }

  static void expect_loaded(const nlohmann::json& s, int steps) {
    EXPECT_EQ(s.value("steps", -1), steps) << s.dump();
    EXPECT_GT(s.value("images", 0), 0) << s.dump();
    EXPECT_EQ(s.value("images_decoded", -1), s.value("images", -2)) << s.dump();
    EXPECT_EQ(s["errors"], nlohmann::json::array()) << s.dump();
  }

  static fs::path dir_;
  static Command setup_;
  std::string chromium_;
};

fs::path ViewInBrowser::dir_;
Command ViewInBrowser::setup_;

TEST_F(ViewInBrowser, TraceWindowLoadsEveryStepAndTheFragmentOpensAStep) {
  // --from/--to keep steps 11..20 of the 60; the fragment opens one of them
  const std::string page = view("'" + path("a.trace") + "' --from 11 --to 20", "trace.html");
  const nlohmann::json s = summary(page, "#step=17");
  expect_loaded(s, 10);
  EXPECT_EQ(s.value("step", -1), 17) << s.dump();
  EXPECT_EQ(s.value("runs", -1), 1);
  EXPECT_EQ(s.value("net_steps", -1), 0) << "a trace alone has no network outputs";
}

TEST_F(ViewInBrowser, DiffMarksTheStepLoadkitDiffReports) {
  const Command d = run(
      "'" + kLoadkit + "' diff '" + path("a.trace") + "' '" + path("b.trace") + "'", "/dev/null");
  ASSERT_EQ(d.status, 1) << "the two epsilons' traces differ: " << d.out;
  const std::string key = "first difference at step ";
  const std::size_t at = d.out.find(key);
  ASSERT_NE(at, std::string::npos) << d.out;
  const int step = std::stoi(d.out.substr(at + key.size()));
  ASSERT_GT(step, 0);
  const std::string page =
      view("--diff '" + path("a.trace") + "' '" + path("b.trace") + "'", "diff.html");
  const nlohmann::json s = summary(page);
  expect_loaded(s, 60);
  EXPECT_EQ(s.value("runs", -1), 2);
  EXPECT_EQ(s.value("step", -1), 1) << "without a fragment the first step opens";
  EXPECT_EQ(s.value("diverge_step", -2), step) << "the page's own comparison";
  EXPECT_EQ(s.value("diverge_reported", -2), step) << "what the command embedded";
}

TEST_F(ViewInBrowser, CheckpointEpisodeShowsNetworkOutputsAndScreenshotIsNotBlank) {
  const std::string page = view("--checkpoint '" + path("run/checkpoint.bin") +
                                    "' --task fill-cup --seed 3 --steps 30 --epsilon 0.3",
                                "ckpt.html");
  const nlohmann::json s = summary(page, "#step=5");
  expect_loaded(s, 30);
  EXPECT_EQ(s.value("net_steps", -1), 30) << s.dump();
  EXPECT_EQ(s.value("step", -1), 5);

  const std::string shot = path("shot.png");
  chromium(page, "#step=5", "--screenshot='" + shot + "'");
  png_image img{};
  img.version = PNG_IMAGE_VERSION;
  ASSERT_TRUE(png_image_begin_read_from_file(&img, shot.c_str())) << "no screenshot";
  img.format = PNG_FORMAT_RGB;
  std::vector<std::uint8_t> px(PNG_IMAGE_SIZE(img));
  ASSERT_TRUE(png_image_finish_read(&img, nullptr, px.data(), 0, nullptr));
  std::set<std::uint32_t> colours;
  for (std::size_t i = 0; i + 2 < px.size(); i += 3)
    colours.insert(static_cast<std::uint32_t>(px[i]) << 16 | px[i + 1] << 8 | px[i + 2]);
  // a blank or failed page has a handful of colours; the frame, patches and text have many
  EXPECT_GT(colours.size(), 200u) << "the screenshot looks blank";
}

}  // namespace

namespace {

TEST_F(ViewInBrowser, LoggedEpisodeWithTheRunsCheckpointAndBadInput) {
  const std::string page = view("'" + path("run") + "' --last-evaluation", "ep.html");
  const nlohmann::json s = summary(page, "#step=500");
  expect_loaded(s, 500);
  EXPECT_EQ(s.value("net_steps", -1), 500) << "the run's checkpoint is read";
  EXPECT_EQ(s.value("step", -1), 500);
  EXPECT_EQ(read_text(view("'" + path("run") + "' --episode 0", "ep0.html")), read_text(page))
      << "the last evaluation episode is record 0 here";
  // bad input: one line on stderr, non-zero exit, no page
  for (const std::string& bad :
       {"'" + path("run") + "'", "'" + path("run") + "' --episode 999999",
        "'" + path("nothing.trace") + "'", "'" + path("a.trace") + "' --from 50 --to 40",
        "'" + path("a.trace") + "' --from 61", "--diff '" + path("a.trace") + "'",
        "--checkpoint '" + path("a.trace") + "'",
        "'" + path("a.trace") + "' --checkpoint '" + path("run/checkpoint.bin") + "'"}) {
    const std::string err = path("bad.err");
    const Command b =
        run("'" + kLoadkit + "' view " + bad + " --out '" + path("bad.html") + "'", err);
    EXPECT_NE(b.status, 0) << bad;
    const std::string e = read_text(err);
    EXPECT_EQ(std::count(e.begin(), e.end(), '\n'), 1) << bad << ": " << e;
    EXPECT_EQ(e.rfind("loadkit: ", 0), 0u) << e;
    EXPECT_FALSE(fs::exists(path("bad.html"))) << bad;
  }
}

}  // namespace
