// `loadkit diff TRACE_A TRACE_B`: the first step where two traces diverge.
//
//   loadkit diff a.trace b.trace     # "traces identical (500 steps)" or the first differing
//                                    # step with the Data fields that differ (A vs B)
//
// Exit status 0 when identical, 1 when they differ (the report is on stdout).
#include <cstdio>
#include <memory>
#include <string>

#include "cli/commands.h"
#include "kitchen/replay.h"
#include "kitchen/trace.h"
#include "kitchen/trace_file.h"

namespace cli {

namespace {

struct DiffOptions {
  std::string a, b;
};

void run_diff(const DiffOptions& o) {
  kitchen::Trace a, b;
  std::string err;
  if (!kitchen::load_trace(o.a, &a, &err)) throw Error(err);
  if (!kitchen::load_trace(o.b, &b, &err)) throw Error(err);
  const kitchen::TraceDiff d = kitchen::diff_traces(a, b);
  if (d.header_differs) std::printf("headers differ:\n%s", d.header_report.c_str());
  if (!d.differs) {
    std::printf("traces identical (%zu steps)\n", a.steps.size());
    std::fflush(stdout);
    return;
  }
  std::printf("%s", d.report.c_str());
  std::fflush(stdout);
  throw Error("traces differ at step " + std::to_string(d.step));
}

}  // namespace

void add_diff_command(CLI::App& app) {
  auto o = std::make_shared<DiffOptions>();
  CLI::App* c = app.add_subcommand("diff", "First step where two traces diverge");
  c->add_option("TRACE_A", o->a, "Expected trace")->required();
  c->add_option("TRACE_B", o->b, "Trace to compare")->required();
  c->callback([o] { run_diff(*o); });
}

}  // namespace cli
