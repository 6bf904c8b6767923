// `loadkit sweep` as a user runs it: the binary in the build tree, real train processes.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>

namespace {

const std::string kLoadkit = LOADKIT_BINARY_DIR "/loadkit";
// A tiny cell: a few seconds with two evaluations and checkpoints (docs/sweeps.md).
const std::string kTiny =
    " --preset tiny --steps 1200 --eval-every 300 --eval-frames 60 --learn-start 200 --replay 1024"
    " --sil 1024";

struct Out {
  int status = 0;
  std::string text;
};

// Runs a shell command with stderr merged into stdout.
Out sh(const std::string& cmd) {
  Out o;
  std::FILE* p = popen((cmd + " 2>&1").c_str(), "r");
  char buf[4096];
  std::size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) o.text.append(buf, n);
  const int ws = pclose(p);
  o.status = WIFEXITED(ws) ? WEXITSTATUS(ws) : 128 + WTERMSIG(ws);
  return o;
}

std::string read(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

bool exists(const std::string& path) {
  return access(path.c_str(), F_OK) == 0;
}

int lines(const std::string& s) {
  int n = 0;
  for (const char ch : s) n += ch == '\n';
  return n;
}

int count(const std::string& text, const std::string& what) {
  int n = 0;
  for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

std::string fresh(const std::string& name) {
  const std::string d = ::testing::TempDir() + name;
  std::system(("rm -rf '" + d + "'").c_str());
  return d;
}

// A refusal: non-zero, one line "loadkit: ..." holding `want` ("loadkit: error: ..." from a
// command, "loadkit: --flag: ..." from the option parser).
void expect_refused(const Out& o, const std::string& want) {
  EXPECT_NE(o.status, 0) << o.text;
  EXPECT_EQ(lines(o.text), 1) << o.text;
  EXPECT_EQ(o.text.rfind("loadkit: ", 0), 0u) << o.text;
  EXPECT_NE(o.text.find(want), std::string::npos) << o.text;
}

// A fresh sweep directory `name` planned with tiny fill-cup oracle cells of `seeds`.
std::string plan_tiny_oracle(const std::string& name, const std::string& seeds) {
  const std::string d = fresh(name);
  const Out o = sh(kLoadkit + " sweep plan --tasks fill-cup --agents oracle --seeds " + seeds +
                   kTiny + " --out " + d);
  EXPECT_EQ(o.status, 0) << o.text;
  return d;
}

TEST(SweepCommand, PlanIsANoOpWithTheSameSettingsAndRefusesOthers) {
  const std::string d = fresh("loadkit_sweep_plan");
  const std::string plan = kLoadkit +
                           " sweep plan --tasks fill-cup,toast-bread --agents oracle,load"
                           " --seeds 1-2" +
                           kTiny + " --out " + d;
  const Out first = sh(plan);
  ASSERT_EQ(first.status, 0) << first.text;
  EXPECT_NE(first.text.find("planned 8 cells (2 tasks x 2 agents x 2 seeds)"), std::string::npos);
  const std::string manifest = read(d + "/manifest.tsv");
  EXPECT_EQ(lines(manifest), 10);
  EXPECT_NE(manifest.find("7\ttoast-bread\tload\t2\ttoast-bread-load-2\tloadkit train --task "
                          "toast-bread --agent load --seed 2 --preset tiny --replay 1024 --sil 1024"
                          " --steps 1200 --eval-every 300 --eval-frames 60 --learn-start 200 "
                          "--out toast-bread-load-2\n"),
            std::string::npos)
      << manifest;
  EXPECT_TRUE(exists(d + "/sweep.sbatch"));
  EXPECT_TRUE(exists(d + "/logs"));
  // the same settings typed in another order, and a default given explicitly: a no-op
  const Out again =
      sh(kLoadkit + " sweep plan --out " + d + " --seeds 1,2 --tasks " +
         "fill-cup,toast-bread --agents oracle,load --lr 1.8e-5 --sil 1024 --replay 1024 " +
         "--learn-start 200 --eval-frames 60 --eval-every 300 --steps 1200 " + "--preset tiny");
  EXPECT_EQ(again.status, 0) << again.text;
  EXPECT_NE(again.text.find("same settings): nothing written"), std::string::npos) << again.text;
  EXPECT_EQ(read(d + "/manifest.tsv"), manifest);
  // other settings: refused in one line, nothing overwritten
  expect_refused(sh(plan + " --lr 0.001"), "already holds a sweep with other settings");
  expect_refused(sh(kLoadkit + " sweep plan --tasks fill-cup --agents oracle,load --seeds 1-2" +
                    kTiny + " --out " + d),
                 "it has 8 cells, this plan 4");
  EXPECT_EQ(read(d + "/manifest.tsv"), manifest);
  EXPECT_FALSE(exists(d + "/manifest.tsv.tmp"));
}

// --protocol and a negated flag reach every cell's command as train reads them.
TEST(SweepCommand, PlanPassesTheProtocolAndNegatedFlags) {
  const std::string d = fresh("loadkit_sweep_protocol");
  const Out o = sh(kLoadkit + " sweep plan --tasks toast-bread --agents load --seeds 3" + kTiny +
                   " --protocol results --no-sil-bound --out " + d);
  ASSERT_EQ(o.status, 0) << o.text;
  const std::string m = read(d + "/manifest.tsv");
  EXPECT_NE(m.find("loadkit train --task toast-bread --agent load --seed 3 --protocol results "),
            std::string::npos)
      << m;
  EXPECT_NE(m.find(" --no-sil-bound "), std::string::npos) << m;
  const Out st = sh(kLoadkit + " sweep status " + d + " --json");
  EXPECT_EQ(st.status, 0) << st.text;
  EXPECT_NE(st.text.find("\"steps\": 1200"), std::string::npos) << st.text;
  // the same sweep with the bound on is another sweep
  expect_refused(sh(kLoadkit + " sweep plan --tasks toast-bread --agents load --seeds 3" + kTiny +
                    " --protocol results --out " + d),
                 "has other train settings");
}

TEST(SweepCommand, BadInputIsOneLineAndWritesNothing) {
  const std::string d = fresh("loadkit_sweep_bad");
  const std::string base = kLoadkit + " sweep plan --seeds 1" + kTiny;
  expect_refused(sh(base + " --tasks fill-mug --agents load --out " + d),
                 "unknown task 'fill-mug'");
  expect_refused(sh(base + " --tasks fill-cup --agents lod --out " + d), "unknown agent 'lod'");
  expect_refused(sh(base + " --tasks fill-cup --agents load --patch 48 --out " + d),
                 "--patch: 48 is not one of 32|64");
  expect_refused(sh(kLoadkit + " sweep plan --seeds 3-1 --tasks fill-cup --agents load --out " + d),
                 "bad seed list");
  EXPECT_FALSE(exists(d));
  // an output that cannot be written: its parent is a file
  std::ofstream(d + "_file") << "x";
  expect_refused(sh(base + " --tasks fill-cup --agents load --out " + d + "_file/sweep"),
                 "is not a directory");
  // a cell directory that holds another run: refused at plan, nothing written
  std::system(("mkdir -p '" + d + "/fill-cup-load-1'").c_str());
  std::ofstream(d + "/fill-cup-load-1/config.txt") << "task fill-cup\nagent load\nseed 1\n";
  expect_refused(sh(base + " --tasks fill-cup --agents load --out " + d), "holds another run");
  EXPECT_FALSE(exists(d + "/manifest.tsv"));
  EXPECT_FALSE(exists(d + "/sweep.sbatch"));
  std::system(("rm -rf '" + d + "'").c_str());

  // a hand-edited manifest: every command refuses it with the line, nothing is run
  ASSERT_EQ(sh(base + " --tasks fill-cup --agents load,oracle --out " + d).status, 0);
  const std::string good = read(d + "/manifest.tsv");
  std::string bad = good;
  bad.replace(bad.find("\toracle\t"), 8, "\torcle\t");
  std::ofstream(d + "/manifest.tsv", std::ios::binary) << bad;
  for (const char* cmd : {"run", "status", "slurm", "cell"})
    expect_refused(sh(kLoadkit + " sweep " + cmd + " " + d + (cmd[0] == 'c' ? " 0" : "")),
                   "manifest.tsv line 4: unknown agent 'orcle'");
  bad = good;
  bad.replace(bad.find("--steps 1200"), 12, "--steps zero");
  std::ofstream(d + "/manifest.tsv", std::ios::binary) << bad;
  expect_refused(sh(kLoadkit + " sweep status " + d), "cell 0: train refuses the command");
  EXPECT_FALSE(exists(d + "/fill-cup-load-1"));
  std::ofstream(d + "/manifest.tsv", std::ios::binary) << good;

  // a cell directory that holds another run: run and status refuse, its files untouched
  std::system(("mkdir -p '" + d + "/fill-cup-oracle-1'").c_str());
  std::ofstream(d + "/fill-cup-oracle-1/config.txt") << "task fill-cup\nagent oracle\nseed 9\n";
  expect_refused(sh(kLoadkit + " sweep run " + d), "fill-cup-oracle-1 holds another run");
  EXPECT_EQ(read(d + "/fill-cup-oracle-1/config.txt"), "task fill-cup\nagent oracle\nseed 9\n");
  EXPECT_FALSE(exists(d + "/fill-cup-load-1"));
  std::system(("rm -rf '" + d + "/fill-cup-oracle-1'").c_str());

  // no sbatch on PATH: one line, nothing submitted or written
  expect_refused(sh("PATH=/nonexistent " + kLoadkit + " sweep slurm " + d), "sbatch not found");
  EXPECT_FALSE(exists(d + "/logs/submissions.txt"));
  expect_refused(sh(kLoadkit + " sweep cell " + d + " 2"), "cell 2 is not in");
  expect_refused(sh(kLoadkit + " sweep run " + d + " --jobs 0"), "--jobs must lie in");
}

pid_t spawn(const std::vector<std::string>& args, const std::string& out) {
  const pid_t pid = fork();
  if (pid == 0) {
    const int fd = open(out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    dup2(fd, 1);
    dup2(fd, 2);
    std::vector<char*> argv;
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execv(argv[0], argv.data());
    _exit(127);
  }
  return pid;
}

int wait_status(pid_t pid) {
  int ws = 0;
  waitpid(pid, &ws, 0);
  return WIFEXITED(ws) ? WEXITSTATUS(ws) : 128 + WTERMSIG(ws);
}

// Two cells, one failing (a file where its run directory should be): the failure is reported
// with its log's last line, the other cell runs to its end. Then a sweep stopped by SIGINT
// while its cell runs continues from the checkpoint on the next `sweep run`.
TEST(SweepCommand, RunReportsAFailedCellAndResumesAfterSigint) {
  const std::string d = plan_tiny_oracle("loadkit_sweep_run", "1-2");
  // cell 0 cannot make its run directory: a file of that name is in the way
  std::ofstream(d + "/fill-cup-oracle-1") << "in the way";
  const Out r = sh(kLoadkit + " sweep run " + d + " --jobs 2");
  EXPECT_EQ(r.status, 1) << r.text;
  EXPECT_NE(r.text.find("sweep: cell 0 (fill-cup-oracle-1) failed (exit 1): loadkit: error: cannot "
                        "create run directory fill-cup-oracle-1"),
            std::string::npos)
      << r.text;
  EXPECT_NE(r.text.find("loadkit: error: 1 of 2 cells failed"), std::string::npos) << r.text;
  EXPECT_TRUE(exists(d + "/fill-cup-oracle-2/summary.txt"));
  // the log opens with the command, whose one --threads shares the usable cores between the
  // two cells at once
  const int share = std::max(1, std::atoi(sh("nproc").text.c_str()) / 2);
  const std::string log2 = read(d + "/logs/fill-cup-oracle-2.log");
  EXPECT_NE(log2.find(": loadkit train --task fill-cup --agent oracle --seed 2 "),
            std::string::npos)
      << log2;
  EXPECT_NE(log2.find(" --out fill-cup-oracle-2 --threads " + std::to_string(share) + " ==\n"),
            std::string::npos)
      << log2;
  EXPECT_EQ(count(log2, "--threads"), 1) << log2;
  const Out st = sh(kLoadkit + " sweep status " + d);
  EXPECT_NE(st.text.find("failed"), std::string::npos) << st.text;
  EXPECT_NE(st.text.find("2 cells: 1 done, 0 running, 1 failed, 0 pending"), std::string::npos)
      << st.text;

  // SIGINT while cell 0 runs (after its first checkpoint): it stops with a checkpoint
  std::remove((d + "/fill-cup-oracle-1").c_str());
  const pid_t pid = spawn({kLoadkit, "sweep", "run", d, "--jobs", "1"}, d + "/run.out");
  const std::string ckpt = d + "/fill-cup-oracle-1/checkpoint.bin";
  for (int i = 0; i < 600 && !exists(ckpt); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  ASSERT_TRUE(exists(ckpt));
  kill(pid, SIGINT);
  EXPECT_EQ(wait_status(pid), 130) << read(d + "/run.out");
  EXPECT_NE(read(d + "/run.out").find("sweep stopped by SIGINT"), std::string::npos);
  EXPECT_FALSE(exists(d + "/fill-cup-oracle-1/summary.txt"));
  EXPECT_NE(sh(kLoadkit + " sweep status " + d).text.find("resumes from its checkpoint"),
            std::string::npos);
  const Out again = sh(kLoadkit + " sweep run " + d + " --threads 2");
  EXPECT_EQ(again.status, 0) << again.text;
  EXPECT_TRUE(exists(d + "/fill-cup-oracle-1/summary.txt"));
  const std::string log = read(d + "/logs/fill-cup-oracle-1.log");
  EXPECT_NE(log.find("cell 0 resumes"), std::string::npos) << log;
  // a resume gets --threads too (a checkpoint does not keep it): --threads 2 on the command
  // line of this one
  EXPECT_NE(log.find(": loadkit train --resume fill-cup-oracle-1 --threads 2 ==\n"),
            std::string::npos)
      << log;
  // one row per evaluation, none repeated across the stop
  const std::string m = read(d + "/fill-cup-oracle-1/metrics.csv");
  EXPECT_EQ(lines(m), 5) << m;
  const Out json = sh(kLoadkit + " sweep status " + d + " --json");
  EXPECT_NE(json.text.find("\"state\": \"done\""), std::string::npos) << json.text;
  EXPECT_EQ(json.text.find("\"state\": \"failed\""), std::string::npos) << json.text;
}

long file_size(const std::string& path) {
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  return in ? static_cast<long>(in.tellg()) : -1;
}

// --slim: a cell done before (with its full checkpoint) and a cell trained now are both
// slimmed once, their checkpoints shrink and still serve eval and a resume's rebuild; a
// second --slim run slims nothing; status shows it.
TEST(SweepCommand, SlimReplacesDoneCheckpointsOnce) {
  const std::string d = plan_tiny_oracle("loadkit_sweep_slim", "1-2");
  const Out first = sh(kLoadkit + " sweep cell " + d + " 0");
  ASSERT_EQ(first.status, 0) << first.text;
  const std::string c0 = d + "/fill-cup-oracle-1/checkpoint.bin";
  const std::string c1 = d + "/fill-cup-oracle-2/checkpoint.bin";
  const long full = file_size(c0);
  ASSERT_GT(full, 0);
  EXPECT_FALSE(exists(d + "/logs/fill-cup-oracle-1.slim"));
  const std::string metrics0 = read(d + "/fill-cup-oracle-1/metrics.csv");

  const Out r = sh(kLoadkit + " sweep run " + d + " --jobs 1 --slim");
  ASSERT_EQ(r.status, 0) << r.text;
  EXPECT_NE(r.text.find("all 2 cells done, 2 slimmed"), std::string::npos) << r.text;
  for (const std::string& c : {c0, c1}) {
    EXPECT_GT(file_size(c), 0) << c;
    EXPECT_LT(file_size(c), full / 2) << c;
  }
  EXPECT_TRUE(exists(d + "/logs/fill-cup-oracle-1.slim"));
  EXPECT_TRUE(exists(d + "/logs/fill-cup-oracle-2.slim"));
  EXPECT_EQ(read(d + "/fill-cup-oracle-1/metrics.csv"), metrics0);  // the run's record stays
  const std::string log0 = read(d + "/logs/fill-cup-oracle-1.log");
  EXPECT_EQ(count(log0, "slims its checkpoint"), 1) << log0;
  EXPECT_NE(log0.find("slim: step 1200"), std::string::npos) << log0;
  const Out json = sh(kLoadkit + " sweep status " + d + " --json");
  EXPECT_EQ(count(json.text, "\"slim\": true"), 2) << json.text;
  EXPECT_NE(sh(kLoadkit + " sweep status " + d).text.find("slim checkpoint"), std::string::npos);

  // nothing left to slim: no second slim, in the runner or in a cell of its own
  const Out again = sh(kLoadkit + " sweep run " + d + " --slim");
  EXPECT_EQ(again.status, 0) << again.text;
  EXPECT_NE(again.text.find("all 2 cells done;"), std::string::npos) << again.text;
  const Out cell = sh(kLoadkit + " sweep cell " + d + " 1 --slim");
  EXPECT_EQ(cell.status, 0) << cell.text;
  EXPECT_EQ(count(read(d + "/logs/fill-cup-oracle-2.log"), "slims its checkpoint"), 1);
  // the slim checkpoint is a policy and a resumable state (its buffers rebuilt from the log)
  const Out ev = sh(kLoadkit + " eval --checkpoint " + c1 + " --episodes 1");
  EXPECT_EQ(ev.status, 0) << ev.text;
  const Out more = sh(kLoadkit + " train --resume " + d + "/fill-cup-oracle-2 --steps 1300");
  EXPECT_EQ(more.status, 0) << more.text;
  EXPECT_NE(more.text.find("rebuilding the replay and SIL buffers"), std::string::npos)
      << more.text;
}

// A slim that cannot be done (the run's episode log is gone, so its buffers cannot be
// rebuilt) keeps the full checkpoint, is reported with the log's reason, and fails the run.
TEST(SweepCommand, AFailedSlimKeepsTheFullCheckpoint) {
  const std::string d = plan_tiny_oracle("loadkit_sweep_slim_fails", "1");
  ASSERT_EQ(sh(kLoadkit + " sweep cell " + d + " 0").status, 0);
  const std::string ckpt = d + "/fill-cup-oracle-1/checkpoint.bin";
  const std::string before = read(ckpt);
  std::remove((d + "/fill-cup-oracle-1/episodes.bin").c_str());
  const Out r = sh(kLoadkit + " sweep run " + d + " --slim");
  EXPECT_EQ(r.status, 1) << r.text;
  EXPECT_NE(r.text.find("sweep: cell 0 (fill-cup-oracle-1) is done but its slim failed (exit 1; "
                        "the full checkpoint is kept): loadkit: error: "),
            std::string::npos)
      << r.text;
  EXPECT_NE(r.text.find("loadkit: error: 1 done cells could not be slimmed"), std::string::npos)
      << r.text;
  EXPECT_EQ(read(ckpt), before);
  EXPECT_FALSE(exists(d + "/logs/fill-cup-oracle-1.slim"));
  const Out cell = sh(kLoadkit + " sweep cell " + d + " 0 --slim");
  EXPECT_EQ(cell.status, 1) << cell.text;
  EXPECT_NE(cell.text.find("is done but its slim failed"), std::string::npos) << cell.text;
  EXPECT_EQ(read(ckpt), before);
}

}  // namespace
