# tests/<module>/<file>_test.cc mirror the source tree; one GoogleTest binary per module.
include(GoogleTest)
# The CLI's tests are the cli.* cases below: they run the binary as a user does.
foreach(module arena engine kitchen nets agent fuzz)
  file(GLOB _test_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/*_test.cc)
  add_executable(${module}_tests ${_test_srcs})
  target_include_directories(${module}_tests PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(${module}_tests PRIVATE loadkit_agent loadkit_kitchen loadkit_nets
                        loadkit_engine loadkit_arena GTest::gtest GTest::gtest_main PNG::PNG)
  target_compile_definitions(${module}_tests PRIVATE
    LOADKIT_SOURCE_DIR="${PROJECT_SOURCE_DIR}" LOADKIT_BINARY_DIR="${PROJECT_BINARY_DIR}")
  gtest_discover_tests(${module}_tests DISCOVERY_TIMEOUT 120
                       WORKING_DIRECTORY ${PROJECT_BINARY_DIR} PROPERTIES LABELS ${module})
endforeach()

# `loadkit view` pages in headless Chromium: a binary of its own, labelled browser (a real
# browser start-up per page, ~10 s each here), which the sanitizer tree leaves out.
add_executable(view_browser_tests cli/view_command_test.cc)
target_link_libraries(view_browser_tests PRIVATE GTest::gtest GTest::gtest_main PNG::PNG
                      nlohmann_json::nlohmann_json loadkit_flags)
target_compile_definitions(view_browser_tests PRIVATE LOADKIT_BINARY_DIR="${PROJECT_BINARY_DIR}")
add_dependencies(view_browser_tests loadkit)
gtest_discover_tests(view_browser_tests DISCOVERY_TIMEOUT 120 WORKING_DIRECTORY ${PROJECT_BINARY_DIR}
                     PROPERTIES LABELS browser TIMEOUT 300)

# `loadkit sweep` run as a user runs it (real train processes of tiny cells, a few seconds
# each): a GoogleTest binary of its own, as it links no library, only starts the binary.
add_executable(cli_sweep_tests cli/sweep_command_test.cc)
target_link_libraries(cli_sweep_tests PRIVATE GTest::gtest GTest::gtest_main loadkit_flags)
target_compile_definitions(cli_sweep_tests PRIVATE LOADKIT_BINARY_DIR="${PROJECT_BINARY_DIR}")
add_dependencies(cli_sweep_tests loadkit)
gtest_discover_tests(cli_sweep_tests DISCOVERY_TIMEOUT 120 WORKING_DIRECTORY ${PROJECT_BINARY_DIR}
                     PROPERTIES LABELS cli TIMEOUT 600)

# The CLI is tested as a user runs it: bad input must give one line and a non-zero exit.
add_test(NAME cli.version_prints_fingerprint COMMAND ${PROJECT_BINARY_DIR}/loadkit version)
set_tests_properties(cli.version_prints_fingerprint PROPERTIES
  PASS_REGULAR_EXPRESSION "fingerprint [0-9a-f]+" LABELS cli)
add_test(NAME cli.unknown_subcommand_fails COMMAND ${PROJECT_BINARY_DIR}/loadkit frobnicate)
set_tests_properties(cli.unknown_subcommand_fails PROPERTIES WILL_FAIL TRUE LABELS cli)
add_test(NAME cli.help_lists_version COMMAND ${PROJECT_BINARY_DIR}/loadkit --help)
set_tests_properties(cli.help_lists_version PROPERTIES PASS_REGULAR_EXPRESSION "version" LABELS cli)

# The kitchen through the CLI: every task solvable from every spawn, the step bench runs
# allocation-free, and an unknown task is refused. The tasks come from the task table
# (`loadkit solve --list-tasks`), never from a list typed here.
add_test(NAME cli.solve_all_tasks_all_spawns
         COMMAND sh -c "set -e; L='${PROJECT_BINARY_DIR}/loadkit'; n=$($L solve --list-tasks | wc -l); test $n -gt 0; $L solve --task all --spawns all > cli_solve.out; cat cli_solve.out; test $(grep -cE ' solved ([1-9][0-9]*)/\\1 ' cli_solve.out) -eq $n; tail -n 1 cli_solve.out | grep -qE '^solved ([1-9][0-9]*)/\\1$'; echo solve-all-ok $n tasks")
set_tests_properties(cli.solve_all_tasks_all_spawns PROPERTIES
  PASS_REGULAR_EXPRESSION "solve-all-ok [1-9][0-9]* tasks" LABELS cli)
add_test(NAME cli.bench_env_has_no_allocations
         COMMAND ${PROJECT_BINARY_DIR}/loadkit bench env --json --steps 20000)
set_tests_properties(cli.bench_env_has_no_allocations PROPERTIES
  PASS_REGULAR_EXPRESSION "\"allocs_per_step\":0(\\.0+)?[,}]" LABELS cli)
add_test(NAME cli.unknown_task_fails COMMAND ${PROJECT_BINARY_DIR}/loadkit solve --task no-such-task)
set_tests_properties(cli.unknown_task_fails PROPERTIES WILL_FAIL TRUE LABELS cli)

# Traces through the CLI: record -> replay has no divergence; a damaged trace is refused.
add_test(NAME cli.record_then_replay_has_no_divergence
         COMMAND sh -c "'${PROJECT_BINARY_DIR}/loadkit' record --task cook-potato --seed 7 --steps 300 --out cli_test.trace && '${PROJECT_BINARY_DIR}/loadkit' replay cli_test.trace && '${PROJECT_BINARY_DIR}/loadkit' diff cli_test.trace cli_test.trace"
         WORKING_DIRECTORY ${PROJECT_BINARY_DIR})
set_tests_properties(cli.record_then_replay_has_no_divergence PROPERTIES
  PASS_REGULAR_EXPRESSION "replayed 300 steps, 0 divergences" LABELS cli)
# The scripted solver recorded on every task replays with no divergence and succeeds.
add_test(NAME cli.record_scripted_every_task_replays
         COMMAND sh -c "set -e; for t in $('${PROJECT_BINARY_DIR}/loadkit' solve --list-tasks); do '${PROJECT_BINARY_DIR}/loadkit' record --task $t --seed 5 --policy scripted --out cli_scripted.trace | grep -q 'scripted solver: success'; '${PROJECT_BINARY_DIR}/loadkit' replay cli_scripted.trace | grep -q ', 0 divergences'; done; echo scripted-every-task-ok"
         WORKING_DIRECTORY ${PROJECT_BINARY_DIR})
set_tests_properties(cli.record_scripted_every_task_replays PROPERTIES
  PASS_REGULAR_EXPRESSION "scripted-every-task-ok" LABELS cli)
# bench explore: the epsilon = 1 policy of the learner, counted; an unknown task is refused.
add_test(NAME cli.bench_explore_counts_episodes
         COMMAND ${PROJECT_BINARY_DIR}/loadkit bench explore --task toast-bread --episodes 3 --json)
set_tests_properties(cli.bench_explore_counts_episodes PROPERTIES
  PASS_REGULAR_EXPRESSION "\"episodes\":3,\"successes\":[0-3],\"success_rate\"" LABELS cli)
add_test(NAME cli.bench_explore_unknown_task
         COMMAND sh -c "out=$('${PROJECT_BINARY_DIR}/loadkit' bench explore --task nope --episodes 1 2>&1); rc=$?; echo \"$out\" | grep -q \"unknown task 'nope'\" && test $rc -ne 0 && echo explore-refused-ok")
set_tests_properties(cli.bench_explore_unknown_task PROPERTIES
  PASS_REGULAR_EXPRESSION "explore-refused-ok" LABELS cli)
# --stages lists the script's interaction stages; a bad --visibility or --draw is refused in
# one line.
add_test(NAME cli.bench_explore_stages
         COMMAND sh -c "set -e; L='${PROJECT_BINARY_DIR}/loadkit'; $L bench explore --task slice-bread --episodes 1 --stages --json --visibility geometric > cli_explore_stages.out; grep -q '\"visibility\":\"geometric\"' cli_explore_stages.out; grep -q '\"stage\":\"Pickup Knife\"' cli_explore_stages.out; grep -q '\"stage\":\"Slice Bread\"' cli_explore_stages.out; if $L bench explore --task slice-bread --episodes 1 --visibility nope 2> cli_explore_stages.err; then exit 1; fi; test $(wc -l < cli_explore_stages.err) -eq 1; $L bench explore --task slice-bread --episodes 1 --json --draw type-first | grep -q '\"draw\":\"type-first\"'; if $L bench explore --task slice-bread --episodes 1 --draw nope 2> cli_explore_draw.err; then exit 1; fi; test $(wc -l < cli_explore_draw.err) -eq 1; echo explore-stages-ok")
set_tests_properties(cli.bench_explore_stages PROPERTIES
  PASS_REGULAR_EXPRESSION "explore-stages-ok" LABELS cli)
# bench reach: every pose of fill-cup rendered once; the cup is reachable and listed from
# some poses and every spawn has a path to one.
add_test(NAME cli.bench_reach_fill_cup
         COMMAND ${PROJECT_BINARY_DIR}/loadkit bench reach --task fill-cup --json)
set_tests_properties(cli.bench_reach_fill_cup PROPERTIES
  PASS_REGULAR_EXPRESSION "\"stage\":\"Pickup Cup\",\"poses_reachable\":[1-9][0-9]*,\"poses_on_screen\":[1-9][0-9]*,\"poses_pixels\":[1-9][0-9]*,.*\"mean_nav_steps\":[0-9]" LABELS cli)
# Without --update-every the preset's default applies (compact 8, tiny 4) and is recorded.
add_test(NAME cli.train_default_update_every_is_the_presets
         COMMAND sh -c "set -e; rm -rf cli_default_ue; '${PROJECT_BINARY_DIR}/loadkit' train --task fill-cup --agent oracle --preset tiny --seed 2 --steps 60 --eval-every 60 --eval-frames 10 --learn-start 20 --replay 1024 --sil 1024 --out cli_default_ue --quiet > /dev/null; grep -q '^update_every 4$' cli_default_ue/config.txt; '${PROJECT_BINARY_DIR}/loadkit' bench train --json --agent oracle --preset compact --steps 16 --learn-start 8 --replay 1024 --sil 1024"
         WORKING_DIRECTORY ${PROJECT_BINARY_DIR})
set_tests_properties(cli.train_default_update_every_is_the_presets PROPERTIES
  PASS_REGULAR_EXPRESSION "\"update_every\":8," LABELS cli)
# --protocol results is the documented flags exactly (same weights, config.txt differs only
# in the protocol line); an explicit flag overrides the protocol before or after it; an
# unknown name is refused in one line that lists the valid ones.
add_test(NAME cli.train_protocol_is_its_flags
         COMMAND sh -c "set -e; rm -rf cli_proto_a cli_proto_b cli_proto_c cli_proto_d; L='${PROJECT_BINARY_DIR}/loadkit'; run='train --task fill-cup --agent load --preset tiny --seed 2 --steps 60 --eval-every 60 --eval-frames 10 --learn-start 20 --replay 1024 --sil 1024 --quiet'; a=$($L $run --protocol results --out cli_proto_a | sed 's/.*weights \\([0-9a-f]*\\) .*/\\1/'); b=$($L $run --update-every 4 --lr 1e-4 --target-tau 0.005 --model-temperature 0.05 --sil-bound --out cli_proto_b | sed 's/.*weights \\([0-9a-f]*\\) .*/\\1/'); test -n \"$a\" && test \"$a\" = \"$b\"; grep -q '^protocol results$' cli_proto_a/config.txt; grep -q '^protocol paper$' cli_proto_b/config.txt; test $(diff cli_proto_a/config.txt cli_proto_b/config.txt | grep -c '^[<>]') -eq 2; $L $run --lr 2e-4 --protocol results --out cli_proto_c > /dev/null; grep -q '^lr 0.0002$' cli_proto_c/config.txt; grep -q '^target_tau 0.005$' cli_proto_c/config.txt; $L $run --protocol results --no-sil-bound --out cli_proto_d > /dev/null; grep -q '^sil_return_bound 0$' cli_proto_d/config.txt; grep -q '^model_temperature 0.05$' cli_proto_d/config.txt; if $L $run --protocol nope --out cli_proto_e 2> cli_proto.err; then exit 1; fi; test $(wc -l < cli_proto.err) -eq 1; cat cli_proto.err; echo protocol-ok $a"
         WORKING_DIRECTORY ${PROJECT_BINARY_DIR})
set_tests_properties(cli.train_protocol_is_its_flags PROPERTIES
  PASS_REGULAR_EXPRESSION "unknown protocol 'nope' \\(expected one of paper, results, matrix\\).*protocol-ok [0-9a-f]+" LABELS cli)
# --protocol matrix is --protocol results --td-bound --epsilon-from-first-success (same
# weights, config.txt differs only in the protocol line); --no-td-bound takes the bound out.
add_test(NAME cli.train_matrix_protocol_is_results_with_both_settings
         COMMAND sh -c "set -e; rm -rf cli_matrix_a cli_matrix_b cli_matrix_c; L='${PROJECT_BINARY_DIR}/loadkit'; run='train --task fill-cup --agent oracle --preset tiny --seed 2 --steps 60 --eval-every 60 --eval-frames 10 --learn-start 20 --replay 1024 --sil 1024 --quiet'; a=$($L $run --protocol matrix --out cli_matrix_a | sed 's/.*weights \\([0-9a-f]*\\) .*/\\1/'); b=$($L $run --protocol results --td-bound --epsilon-from-first-success --out cli_matrix_b | sed 's/.*weights \\([0-9a-f]*\\) .*/\\1/'); test -n \"$a\" && test \"$a\" = \"$b\"; grep -q '^protocol matrix$' cli_matrix_a/config.txt; grep -q '^td_target_bound 1$' cli_matrix_a/config.txt; grep -q '^epsilon_from_first_success 1$' cli_matrix_a/config.txt; test $(diff cli_matrix_a/config.txt cli_matrix_b/config.txt | grep -c '^[<>]') -eq 2; $L $run --protocol matrix --no-td-bound --out cli_matrix_c > /dev/null; if grep -q '^td_target_bound' cli_matrix_c/config.txt; then exit 1; fi; grep -q '^epsilon_from_first_success 1$' cli_matrix_c/config.txt; echo matrix-ok $a"
         WORKING_DIRECTORY ${PROJECT_BINARY_DIR})
set_tests_properties(cli.train_matrix_protocol_is_results_with_both_settings PROPERTIES
  PASS_REGULAR_EXPRESSION "matrix-ok [0-9a-f]+" LABELS cli)
# A trained checkpoint's agent records a trace that replays with no divergence.
add_test(NAME cli.record_checkpoint_policy_replays
         COMMAND sh -c "set -e; rm -rf cli_ckpt_run; '${PROJECT_BINARY_DIR}/loadkit' train --task fill-cup --agent oracle --preset tiny --seed 2 --steps 120 --eval-every 60 --eval-frames 30 --learn-start 20 --update-every 2 --replay 1024 --sil 1024 --out cli_ckpt_run --quiet > /dev/null; '${PROJECT_BINARY_DIR}/loadkit' record --policy cli_ckpt_run/checkpoint.bin --seed 4 --steps 300 --out cli_ckpt.trace | grep -q 'by oracle tiny (epsilon 0.1)'; '${PROJECT_BINARY_DIR}/loadkit' replay cli_ckpt.trace"
         WORKING_DIRECTORY ${PROJECT_BINARY_DIR})
set_tests_properties(cli.record_checkpoint_policy_replays PROPERTIES
  PASS_REGULAR_EXPRESSION "replayed 300 steps, 0 divergences" LABELS cli)
# The pixel bounding box (the default) and the pixel count reach the training kitchen (the
# weights differ on make-salad, whose tomato slices only the box rule lists), config.txt, and
# the checkpoint's policy kitchen (its trace's header says so, and it replays with no
# divergence); so does --layout 1 (other weights, `layout 1` in config.txt); a bad
# visibility and a layout this build lacks are refused in one line.
add_test(NAME cli.train_visibility_and_layout
         COMMAND sh -c "set -e; L='${PROJECT_BINARY_DIR}/loadkit'; rm -rf cli_pb_a cli_pb_b cli_pb_l1; run='train --task make-salad --agent oracle --preset tiny --seed 2 --steps 120 --eval-every 120 --eval-frames 30 --learn-start 20 --update-every 2 --replay 1024 --sil 1024 --quiet'; w() { sed 's/.*weights \\([0-9a-f]*\\) .*/\\1/'; }; a=$($L $run --out cli_pb_a | w); b=$($L $run --visibility rendered --out cli_pb_b | w); c=$($L $run --layout 1 --out cli_pb_l1 | w); test -n \"$a\" && test \"$a\" != \"$b\" && test \"$a\" != \"$c\"; grep -q '^visibility pixel-box$' cli_pb_a/config.txt; grep -q '^layout 2$' cli_pb_a/config.txt; grep -q '^visibility rendered$' cli_pb_b/config.txt; grep -q '^layout 1$' cli_pb_l1/config.txt; $L record --policy cli_pb_a/checkpoint.bin --seed 4 --steps 200 --out cli_pb.trace > /dev/null; $L record --policy cli_pb_b/checkpoint.bin --seed 4 --steps 200 --out cli_pb_b.trace > /dev/null; $L record --policy cli_pb_l1/checkpoint.bin --seed 4 --steps 200 --out cli_pb_l1.trace > /dev/null; $L diff cli_pb.trace cli_pb_b.trace > cli_pb.diff || true; grep -q 'kitchen config / observation settings differ' cli_pb.diff; $L diff cli_pb.trace cli_pb_l1.trace > cli_pb_l1.diff || true; grep -q 'kitchen config / observation settings differ' cli_pb_l1.diff; $L replay cli_pb_l1.trace > /dev/null; if $L $run --layout 3 --out cli_pb_c 2> cli_pb_l.err; then exit 1; fi; test $(wc -l < cli_pb_l.err) -eq 1; cat cli_pb_l.err; if $L $run --visibility box --out cli_pb_c 2> cli_pb.err; then exit 1; fi; test $(wc -l < cli_pb.err) -eq 1; cat cli_pb.err; $L replay cli_pb.trace"
         WORKING_DIRECTORY ${PROJECT_BINARY_DIR})
set_tests_properties(cli.train_visibility_and_layout PROPERTIES
  PASS_REGULAR_EXPRESSION "--layout: 3 .*unknown visibility 'box' \\(expected rendered\\|pixel-box\\).*replayed 200 steps, 0 divergences" LABELS cli)
# loadkit explain: one greedy episode of a trained checkpoint, a CSV row per step (tmp +
# rename) and the summary; a file that is not a checkpoint, and out-of-range flags of explain
# and eval (NaN included), are refused with one line.
add_test(NAME cli.explain_checkpoint_episode
         COMMAND sh -c "set -e; rm -rf cli_explain_run cli_explain.csv; L='${PROJECT_BINARY_DIR}/loadkit'; $L train --task fill-cup --agent load --preset tiny --seed 2 --steps 120 --eval-every 60 --eval-frames 30 --learn-start 20 --update-every 2 --replay 1024 --sil 1024 --out cli_explain_run --quiet > /dev/null; $L explain --checkpoint cli_explain_run/checkpoint.bin --seed 3 --steps 40 --quiet --csv cli_explain.csv > cli_explain.out; test $(wc -l < cli_explain.csv) -eq 41; test ! -e cli_explain.csv.tmp; head -c 100 /dev/urandom > cli_explain_bad.bin; if $L explain --checkpoint cli_explain_bad.bin 2> cli_explain.err; then exit 1; fi; test $(wc -l < cli_explain.err) -eq 1; grep -q 'loadkit: error:' cli_explain.err; for bad in 'explain --epsilon nan' 'explain --epsilon 2' 'explain --steps 0' 'eval --epsilon nan' 'eval --episodes 0'; do if $L $bad --checkpoint cli_explain_run/checkpoint.bin 2> cli_explain.err; then exit 1; fi; test $(wc -l < cli_explain.err) -eq 1; done; cat cli_explain.out"
         WORKING_DIRECTORY ${PROJECT_BINARY_DIR})
set_tests_properties(cli.explain_checkpoint_episode PROPERTIES
  PASS_REGULAR_EXPRESSION "^40 steps, task not completed, return -1.60; 40 greedy; [0-9]+ failed actions" LABELS cli)
# Train 700 steps, resume to 1,400: logged training and evaluation episodes of both halves
# (records 0-3 at 350, 500, 700, 1000; 3 began before the resume) replay exactly; a quiet
# resume prints nothing on stderr.
add_test(NAME cli.replay_episodes_across_resume
         COMMAND sh -c "set -e; rm -rf cli_resume_run; L='${PROJECT_BINARY_DIR}/loadkit'; $L train --task fill-cup --agent oracle --preset tiny --seed 2 --steps 700 --eval-every 350 --eval-frames 520 --learn-start 600 --update-every 20 --replay 1024 --sil 1024 --out cli_resume_run --quiet > /dev/null 2>&1; $L train --resume cli_resume_run --steps 1400 --quiet > /dev/null 2> cli_resume.err; test ! -s cli_resume.err; for k in 0 1 2 3 4; do $L replay cli_resume_run --episode $k; done"
         WORKING_DIRECTORY ${PROJECT_BINARY_DIR})
set_tests_properties(cli.replay_episodes_across_resume PROPERTIES
  PASS_REGULAR_EXPRESSION "episode 0 of fill-cup \\(evaluation episode, evaluation at step 350\\).*final hash matches.*episode 3 of fill-cup \\(training episode, ended at step 1000\\).*final hash matches.*episode 4 of fill-cup \\(evaluation episode, evaluation at step 1050\\): 500 steps, no success, final hash matches"
  LABELS cli)
# loadkit slim: the slim copy of a 700-step run, resumed to 1,400 steps, ends with the
# weights of the full run resumed likewise; a directory without a run is refused in one line.
add_test(NAME cli.slim_copy_resumes_like_the_run
         COMMAND sh -c "set -e; rm -rf cli_slim_run cli_slim_copy; L='${PROJECT_BINARY_DIR}/loadkit'; $L train --task toast-bread --agent oracle --preset tiny --seed 4 --steps 700 --eval-every 350 --eval-frames 100 --learn-start 300 --update-every 20 --replay 1024 --sil 1024 --out cli_slim_run --quiet > /dev/null; $L slim cli_slim_run --out cli_slim_copy | grep -q '^slim: step 700, '; a=$($L train --resume cli_slim_run --steps 1400 --quiet | sed 's/.*weights \\([0-9a-f]*\\) .*/\\1/'); b=$($L train --resume cli_slim_copy --steps 1400 --quiet | sed 's/.*weights \\([0-9a-f]*\\) .*/\\1/'); test -n \"$a\" && test \"$a\" = \"$b\"; if $L slim cli_slim_nothing 2> cli_slim.err; then exit 1; fi; test $(wc -l < cli_slim.err) -eq 1; echo slim-ok $a"
         WORKING_DIRECTORY ${PROJECT_BINARY_DIR})
set_tests_properties(cli.slim_copy_resumes_like_the_run PROPERTIES
  PASS_REGULAR_EXPRESSION "slim-ok [0-9a-f]+" LABELS cli)
# SIGTERM to `loadkit train` after its first row: one line on stderr, exit status 143, no
# summary.txt, and a checkpoint at the step the line names, which slim rebuilds and checks.
add_test(NAME cli.train_stops_on_sigterm_with_a_checkpoint
         COMMAND sh -c "set -e; rm -rf cli_stop_run cli_stop_copy; L='${PROJECT_BINARY_DIR}/loadkit'; $L train --task toast-bread --agent oracle --preset tiny --seed 4 --steps 1000000 --eval-every 350 --eval-frames 100 --learn-start 300 --update-every 20 --replay 1024 --sil 1024 --out cli_stop_run --quiet > /dev/null 2> cli_stop.err & pid=$!; n=0; until [ -f cli_stop_run/checkpoint.bin ]; do sleep 0.2; n=$((n+1)); [ $n -lt 1500 ]; done; sleep 1; kill -TERM $pid; s=0; wait $pid || s=$?; test $s -eq 143; test $(wc -l < cli_stop.err) -eq 1; step=$(sed -n 's/^loadkit: stopped by SIGTERM at step \\([0-9]*\\), checkpoint written: continue with loadkit train --resume cli_stop_run$/\\1/p' cli_stop.err); test -n \"$step\"; test ! -f cli_stop_run/summary.txt; $L slim cli_stop_run --out cli_stop_copy | grep -q \"^slim: step $step, \"; echo stop-ok $step"
         WORKING_DIRECTORY ${PROJECT_BINARY_DIR})
set_tests_properties(cli.train_stops_on_sigterm_with_a_checkpoint PROPERTIES
  PASS_REGULAR_EXPRESSION "stop-ok [0-9]+" TIMEOUT 600 LABELS cli)
# No byte reaches a file unwritten: a tiny run, its slim copy, a trace and a dataset made
# twice, once under MALLOC_PERTURB_, are the same bytes (checkpoints up to their wall-clock
# field); the slim copy resumes under MALLOC_PERTURB_.
add_test(NAME cli.malloc_perturb_gives_the_same_files
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/cli/malloc_perturb_files_test.sh
                 ${PROJECT_BINARY_DIR}/loadkit ${PROJECT_BINARY_DIR}/cli_perturb)
set_tests_properties(cli.malloc_perturb_gives_the_same_files PROPERTIES
  PASS_REGULAR_EXPRESSION "perturb-ok" TIMEOUT 600 LABELS cli)
# A damaged episode log is refused on resume, a torn tail is cut and reported.
add_test(NAME cli.resume_refuses_a_damaged_episode_log
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/cli/episode_log_damage_test.sh
                 ${PROJECT_BINARY_DIR}/loadkit ${PROJECT_BINARY_DIR}/cli_log_damage)
set_tests_properties(cli.resume_refuses_a_damaged_episode_log PROPERTIES
  PASS_REGULAR_EXPRESSION "log-damage-ok" TIMEOUT 600 LABELS cli)
# A damaged metrics.csv is refused by resume and slim, a damaged config.txt by report.
add_test(NAME cli.damaged_run_text_files_are_refused
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/cli/run_text_damage_test.sh
                 ${PROJECT_BINARY_DIR}/loadkit ${PROJECT_BINARY_DIR}/cli_text_damage)
set_tests_properties(cli.damaged_run_text_files_are_refused PROPERTIES
  PASS_REGULAR_EXPRESSION "text-damage-ok" TIMEOUT 600 LABELS cli)
add_test(NAME cli.replay_refuses_garbage
         COMMAND sh -c "head -c 300 '${PROJECT_BINARY_DIR}/loadkit' > cli_garbage.trace; if '${PROJECT_BINARY_DIR}/loadkit' replay cli_garbage.trace; then echo ACCEPTED; fi"
         WORKING_DIRECTORY ${PROJECT_BINARY_DIR})
# the one-line refusal, and a non-zero exit (ACCEPTED would be printed otherwise)
set_tests_properties(cli.replay_refuses_garbage PROPERTIES
  PASS_REGULAR_EXPRESSION "loadkit: error: .*not a loadkit trace" FAIL_REGULAR_EXPRESSION "ACCEPTED"
  LABELS cli)
# The committed runs: docs/results/runs is one protocol and reports; pooled with an
# earlier protocol's runs of the same (task, agent) it is refused in one line, non-zero.
add_test(NAME cli.report_committed_runs
         COMMAND sh -c "'${PROJECT_BINARY_DIR}/loadkit' report '${PROJECT_SOURCE_DIR}/docs/results/runs' --out cli_report > /dev/null && test -s cli_report/report.md && if '${PROJECT_BINARY_DIR}/loadkit' report '${PROJECT_SOURCE_DIR}/docs/results/runs' '${PROJECT_SOURCE_DIR}/docs/results/earlier/o1-settings' --out cli_report_mixed; then echo ACCEPTED; fi"
         WORKING_DIRECTORY ${PROJECT_BINARY_DIR})
set_tests_properties(cli.report_committed_runs PROPERTIES
  PASS_REGULAR_EXPRESSION "loadkit: error: report: .* \\([a-z-]+, [a-z-]+\\) differ in .*: report each protocol's runs on their own"
  FAIL_REGULAR_EXPRESSION "ACCEPTED" LABELS cli)
# The committed reports are what `loadkit report` makes of the committed run files, byte for
# byte: the main matrix (docs/results/runs -> docs/results/report) and the gate runs of each
# layout (docs/results/gate, docs/results/gate-layout2).
add_test(NAME cli.committed_reports_regenerate
         COMMAND sh -c "set -e; L='${PROJECT_BINARY_DIR}/loadkit'; D='${PROJECT_SOURCE_DIR}/docs/results'; for p in 'runs report' 'gate gate/report' 'gate-layout2 gate-layout2/report' 'gate-layout2-td-bound gate-layout2-td-bound/report' 'gate-layout2-matrix gate-layout2-matrix/report'; do set -- $p; rm -rf cli_regen; $L report $D/$1 --out cli_regen > /dev/null; diff -r cli_regen $D/$2; done; echo regenerated-ok"
         WORKING_DIRECTORY ${PROJECT_BINARY_DIR})
set_tests_properties(cli.committed_reports_regenerate PROPERTIES
  PASS_REGULAR_EXPRESSION "regenerated-ok" LABELS cli)

# Sweeps on Slurm: a one-node cluster started and stopped by the test itself (its own munged,
# slurmctld, slurmd; files under sweep_slurm_scratch/), a tiny sweep with two cells
# interrupted, compared with the same cells run locally. Label slurm; skipped (exit 77,
# with the reason) only where slurm-wlm or munge is not installed or the test is not root.
add_test(NAME cli.sweep_slurm_cluster
         COMMAND bash ${PROJECT_SOURCE_DIR}/tests/cli/sweep_slurm_test.sh
                 ${PROJECT_BINARY_DIR}/loadkit ${PROJECT_BINARY_DIR}/sweep_slurm_scratch)
set_tests_properties(cli.sweep_slurm_cluster PROPERTIES LABELS slurm SKIP_RETURN_CODE 77
                     TIMEOUT 300)

# Style: every C++ file as the committed .clang-format lays it out (STYLE.md). Debian's
# clang-format-14 (scripts/setup.sh); skipped, not failed, where it is not installed.
find_program(LOADKIT_CLANG_FORMAT NAMES clang-format-14 clang-format)
if(LOADKIT_CLANG_FORMAT)
  add_test(NAME style.clang_format
           COMMAND sh -c "find agent arena bench cli engine fuzz kitchen nets python tests -name '*.cc' -o -name '*.h' | sort | xargs '${LOADKIT_CLANG_FORMAT}' --dry-run -Werror"
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(style.clang_format PROPERTIES LABELS style)
else()
  message(STATUS "clang-format not found: style.clang_format not registered")
endif()

# Reliability through the CLI (docs/reliability.md "Command line and environment"). Debian's
# /usr/bin/python3 runs the scripts (standard library only).
find_program(LOADKIT_PYTHON3 NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(LOADKIT_PYTHON3)
  # Every numeric flag of every command (read from --help) refuses negative, overflowing,
  # NaN, infinite and out-of-range values by name in one line; empty paths are refused.
  add_test(NAME cli.number_flags_refuse_bad_values
           COMMAND ${LOADKIT_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/cli/number_flags_test.py
                   ${PROJECT_BINARY_DIR}/loadkit)
  set_tests_properties(cli.number_flags_refuse_bad_values PROPERTIES LABELS cli)
  # Damaged files and abusive flags for every command that reads a file: 0 crashes, hangs,
  # silent acceptances and unclear refusals (classes in cli/damage_corpus_pending.txt aside).
  add_test(NAME cli.damage_corpus
           COMMAND ${LOADKIT_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/cli/damage_corpus_test.py
                   ${PROJECT_BINARY_DIR}/loadkit ${PROJECT_BINARY_DIR}/cli_damage_corpus)
  set_tests_properties(cli.damage_corpus PROPERTIES
    PASS_REGULAR_EXPRESSION "damage-corpus-ok" TIMEOUT 900 LABELS cli)
  # The same trace and tiny run under other CPUs, env -i, locales, time zones,
  # MALLOC_PERTURB_ and another working directory: identical bytes.
  add_test(NAME cli.environment_determinism
           COMMAND ${LOADKIT_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/cli/environment_determinism_test.py
                   ${PROJECT_BINARY_DIR}/loadkit ${PROJECT_BINARY_DIR}/cli_environment_determinism)
  set_tests_properties(cli.environment_determinism PROPERTIES
    PASS_REGULAR_EXPRESSION "environment-determinism-ok" TIMEOUT 900 LABELS cli)
  # Cross-compiler determinism: traces and an episode log recorded by another build (the GCC
  # Release binary, passed to the clang tree by scripts/test.sh) replay here with 0
  # divergences. Skipped, and says so, without one; the environment variable of the same
  # name overrides the cache entry.
  set(LOADKIT_REFERENCE_BINARY "" CACHE FILEPATH
      "Another compiler's loadkit binary, for cli.cross_compiler_replay")
  add_test(NAME cli.cross_compiler_replay
           COMMAND ${LOADKIT_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/cli/cross_compiler_replay_test.py
                   ${PROJECT_BINARY_DIR}/loadkit "${LOADKIT_REFERENCE_BINARY}"
                   ${PROJECT_BINARY_DIR}/cli_cross_compiler_replay)
  set_tests_properties(cli.cross_compiler_replay PROPERTIES
    SKIP_RETURN_CODE 77 TIMEOUT 900 LABELS cli)
else()
  message(STATUS "/usr/bin/python3 not found: the cli reliability scripts are not registered")
endif()
