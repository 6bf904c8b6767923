#include "agent/sweep_manifest.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

namespace {

agent::SweepSpec small_spec() {
  agent::SweepSpec s;
  s.tasks = {"fill-cup", "toast-bread"};
  s.agents = {"load", "oracle"};
  s.seeds = {1, 2};
  s.train_args = {"--preset", "tiny", "--steps", "600", "--sil-bound"};
  return s;
}

// The manifest of small_spec() with line `line` (1-based) replaced by `with`.
std::string edited(int line, const std::string& with) {
  const std::string text = agent::manifest_text(agent::plan_cells(small_spec()));
  std::string out;
  int n = 1;
  std::size_t start = 0;
  while (start < text.size()) {
    const std::size_t end = text.find('\n', start);
    out += (n == line ? with : text.substr(start, end - start)) + "\n";
    start = end + 1;
    ++n;
  }
  return out;
}

std::string refusal(const std::string& text) {
  try {
    agent::parse_manifest(text, "m.tsv");
  } catch (const agent::SweepError& e) {
    return e.what();
  }
  return "ACCEPTED";
}

TEST(SweepManifest, PlansTaskAgentSeedOrderAndRoundTrips) {
  const std::vector<agent::SweepCell> cells = agent::plan_cells(small_spec());
  ASSERT_EQ(cells.size(), 8u);
  EXPECT_EQ(cells[0].run_dir, "fill-cup-load-1");
  EXPECT_EQ(cells[1].run_dir, "fill-cup-load-2");
  EXPECT_EQ(cells[2].run_dir, "fill-cup-oracle-1");
  EXPECT_EQ(cells[7].run_dir, "toast-bread-oracle-2");
  EXPECT_EQ(agent::cell_command(cells[5]),
            "loadkit train --task toast-bread --agent load --seed 2 --preset tiny --steps 600 "
            "--sil-bound --out toast-bread-load-2");
  const std::string text = agent::manifest_text(cells);
  const std::vector<agent::SweepCell> back = agent::parse_manifest(text, "m.tsv");
  ASSERT_EQ(back.size(), cells.size());
  for (std::size_t i = 0; i < cells.size(); ++i) {
    EXPECT_EQ(back[i].index, cells[i].index);
    EXPECT_EQ(back[i].task, cells[i].task);
    EXPECT_EQ(back[i].agent, cells[i].agent);
    EXPECT_EQ(back[i].seed, cells[i].seed);
    EXPECT_EQ(back[i].run_dir, cells[i].run_dir);
    EXPECT_EQ(back[i].train_args, cells[i].train_args);
  }
  EXPECT_EQ(agent::manifest_text(back), text);
}

TEST(SweepManifest, SeedAndNameLists) {
  EXPECT_EQ(agent::parse_seed_list("1-5"), (std::vector<std::uint64_t>{1, 2, 3, 4, 5}));
  EXPECT_EQ(agent::parse_seed_list("1,3,7"), (std::vector<std::uint64_t>{1, 3, 7}));
  EXPECT_EQ(agent::parse_seed_list("2-3,9"), (std::vector<std::uint64_t>{2, 3, 9}));
  for (const char* bad :
       {"", "3-1", "1,1", "2,1", "a", "1-", "-2", "1,,2", "1-100000", "1234567890123456789"})
    EXPECT_THROW(agent::parse_seed_list(bad), agent::SweepError) << bad;
  EXPECT_EQ(agent::parse_name_list("a,b", "task"), (std::vector<std::string>{"a", "b"}));
  EXPECT_THROW(agent::parse_name_list("a,,b", "task"), agent::SweepError);
  EXPECT_THROW(agent::parse_name_list("a,a", "task"), agent::SweepError);
}

TEST(SweepManifest, RefusesUnsafeTrainArgumentsAndHugeMatrices) {
  agent::SweepSpec s = small_spec();
  s.train_args.push_back("--out x;rm");
  EXPECT_THROW(agent::plan_cells(s), agent::SweepError);
  s = small_spec();
  s.seeds.clear();
  EXPECT_THROW(agent::plan_cells(s), agent::SweepError);
  s = small_spec();
  s.seeds = agent::parse_seed_list("1-2000");  // 2 x 2 x 2000 = 8000 > kMaxSweepCells
  EXPECT_THROW(agent::plan_cells(s), agent::SweepError);
}

// Every field of a hand-edited line is checked, and the message names the file and line.
TEST(SweepManifest, HandEditedManifestsAreRefusedWithTheLine) {
  const std::string ok_cmd =
      "loadkit train --task fill-cup --agent load --seed 1 --out fill-cup-load-1";
  const std::pair<std::string, std::string> cases[] = {
      {"0\tfill-cup\tload\t1\tfill-cup-load-1", "expected 6 tab-separated fields"},
      {"1\tfill-cup\tload\t1\tfill-cup-load-1\t" + ok_cmd, "index '1' should be 0"},
      {"x\tfill-cup\tload\t1\tfill-cup-load-1\t" + ok_cmd, "index 'x' should be 0"},
      {"0\tfill-mug\tload\t1\tfill-cup-load-1\t" + ok_cmd, "unknown task 'fill-mug'"},
      {"0\tfill-cup\tlod\t1\tfill-cup-load-1\t" + ok_cmd, "unknown agent 'lod'"},
      {"0\tfill-cup\tload\tone\tfill-cup-load-1\t" + ok_cmd, "seed 'one' is not a number"},
      {"0\tfill-cup\tload\t1\t../elsewhere\t" + ok_cmd, "should be fill-cup-load-1"},
      {"0\tfill-cup\tload\t1\tfill-cup-load-1\trm -rf /", "must start with 'loadkit train'"},
      {"0\tfill-cup\tload\t1\tfill-cup-load-1\tloadkit train --task fill-cup --agent load "
       "--seed 1 --out other",
       "must give --out fill-cup-load-1 once"},
      {"0\tfill-cup\tload\t1\tfill-cup-load-1\tloadkit train --task fill-cup --agent load "
       "--seed 2 --out fill-cup-load-1",
       "must give --seed 1 once"},
      {"0\tfill-cup\tload\t1\tfill-cup-load-1\t" + ok_cmd + " --resume x",
       "must not give --resume"},
      {"0\tfill-cup\tload\t1\tfill-cup-load-1\t" + ok_cmd + "  --lr 1",
       "is empty or has an unsafe"},
      {"0\tfill-cup\tload\t1\tfill-cup-load-1\t" + ok_cmd + " $(id)", "is empty or has an unsafe"},
  };
  for (const auto& [line, want] : cases) {
    const std::string msg = refusal(edited(3, line));
    EXPECT_NE(msg.find("m.tsv line 3: "), std::string::npos) << msg;
    EXPECT_NE(msg.find(want), std::string::npos) << msg;
    EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
  }
  // a line repeated: the second copy has the wrong index; the same run twice is refused too
  const std::string two = agent::manifest_text(agent::plan_cells(small_spec()));
  EXPECT_NE(refusal(edited(4, "1\tfill-cup\tload\t1\tfill-cup-load-1\t" + ok_cmd))
                .find("line 4: run directory 'fill-cup-load-1' is listed twice"),
            std::string::npos);
  EXPECT_NE(refusal(two.substr(0, two.size() - 1)).find("truncated"), std::string::npos);
  EXPECT_NE(refusal("hello\n").find("not a loadkit sweep manifest"), std::string::npos);
  EXPECT_NE(refusal(edited(1, "# loadkit sweep manifest v9")).find("not a loadkit sweep manifest"),
            std::string::npos);
  const std::string header_only = two.substr(0, two.find('\n', two.find('\n') + 1) + 1);
  EXPECT_NE(refusal(header_only).find("no cells"), std::string::npos);
  EXPECT_EQ(refusal(two), "ACCEPTED");
}

// What the sweep_manifest fuzz target found: a list or field with a newline gave a
// two-line message; leading zeros made an accepted manifest that is not what plan writes.
TEST(SweepManifest, RefusalsStayOnOneLineAndNumbersAreCanonical) {
  for (const std::string& bad : {std::string("1\n2"), std::string("\n\0\x01 12-13", 9)}) {
    try {
      agent::parse_seed_list(bad);
      ADD_FAILURE() << "accepted";
    } catch (const agent::SweepError& e) {
      EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("\\x0a"), std::string::npos) << e.what();
    }
  }
  try {
    agent::parse_name_list("a\n,a\n", "task");
    ADD_FAILURE() << "accepted";
  } catch (const agent::SweepError& e) {
    EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << e.what();
  }
  // the total count is capped, not only each range
  EXPECT_THROW(agent::parse_seed_list("0-4000,5000-9000"), agent::SweepError);
  const std::string cmd =
      "loadkit train --task fill-cup --agent load --seed 1 --out fill-cup-load-1";
  EXPECT_NE(refusal(edited(3, "00\tfill-cup\tload\t1\tfill-cup-load-1\t" + cmd))
                .find("index '00' should be 0"),
            std::string::npos);
  const std::string cmd7 =
      "loadkit train --task fill-cup --agent load --seed 07 --out fill-cup-load-7";
  EXPECT_NE(refusal(edited(3, "0\tfill-cup\tload\t07\tfill-cup-load-7\t" + cmd7))
                .find("seed '07' is not a number without leading zeros"),
            std::string::npos);
}

// A manifest.tsv that links to /dev/zero is refused at once, not read until memory runs out.
TEST(SweepManifest, ReadIsBoundedToRegularFiles) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::path(testing::TempDir()) / "sweep_manifest_read";
  fs::remove_all(dir);
  fs::create_directories(dir);
  auto message = [&] {
    try {
      agent::read_manifest(dir.string());
    } catch (const agent::SweepError& e) {
      return std::string(e.what());
    }
    return std::string("ACCEPTED");
  };
  EXPECT_NE(message().find("not a sweep directory"), std::string::npos);
  fs::create_symlink("/dev/zero", dir / "manifest.tsv");
  EXPECT_NE(message().find("is not a regular file"), std::string::npos) << message();
  fs::remove_all(dir);
}

TEST(SweepManifest, SbatchSignalsBeforeTheLimitAndRequeues) {
  const std::string s = agent::sbatch_text("loadkit-x", "/opt/loadkit/bin/loadkit");
  EXPECT_EQ(s.rfind("#!/bin/bash\n", 0), 0u);
  EXPECT_NE(s.find("#SBATCH --signal=B:USR1@120\n"), std::string::npos);
  EXPECT_NE(s.find("#SBATCH --requeue\n"), std::string::npos);
  EXPECT_NE(s.find("#SBATCH --open-mode=append\n"), std::string::npos);
  EXPECT_NE(s.find("#SBATCH --output=logs/slurm-%A_%a.out\n"), std::string::npos);
  // the script's own arguments (sweep slurm --slim) are passed on to the cell
  EXPECT_NE(s.find("exec \"${LOADKIT:-/opt/loadkit/bin/loadkit}\" sweep cell . "
                   "\"$SLURM_ARRAY_TASK_ID\" \"$@\"\n"),
            std::string::npos);
}

}  // namespace
