// Strict parsing of numeric flags, shared by every command. Attach a range where the flag is
// registered; main() then gives every numeric flag that has none the range of its type, so
// no flag of any command accepts a negative, overflowing, non-decimal or non-finite value:
//
//   cmd->add_option("--steps", steps, "...")->check(cli::integer(1, kMaxRunSteps));
//   cmd->add_option("--lr", lr, "...")->check(cli::real(0.0, 1.0, cli::Open::Low));
//   cmd->add_option("--patch", patch, "...")->check(cli::one_of({32, 64}));
//   cmd->add_option("--out", out, "...")->check(cli::non_empty());
//   ...
//   cli::check_every_number(app);  // in main(), after every command is registered
//
// A refused value fails the parse with one line that names the flag and what it accepts,
// e.g. "--seed: -1 is not an integer in 0..18446744073709551615" (main prints it and exits
// with status 2). Integers are decimal only: CLI11 itself reads "010" as octal and "-1" as
// 2^64 - 1 for an unsigned flag; a value these validators pass is rewritten without leading
// zeros, so CLI11 converts exactly the number that was checked.
#pragma once

#include <CLI/CLI.hpp>
#include <cstdint>
#include <initializer_list>

namespace cli {

// Integers in [lo, hi] (lo may be negative, hi may exceed INT64_MAX: seeds use the whole
// unsigned 64-bit range).
CLI::Validator integer(std::int64_t lo, std::uint64_t hi);

// One of a few integers (e.g. the patch sides 32 and 64).
CLI::Validator one_of(std::initializer_list<int> values);

// Which ends of a real range are excluded.
enum class Open { None, Low, High, Both };

// Finite reals in the range [lo, hi] with the ends `open` excludes; never NaN or infinite.
CLI::Validator real(double lo, double hi, Open open = Open::None);

// A path or name that is not the empty string (`--out ''` would write into the current
// directory or create a file named ".tmp").
CLI::Validator non_empty();

// Adds the range of its type to every numeric option of `app` and its subcommands that has
// none of the validators above: UINT 0..2^64-1, INT INT64_MIN..INT64_MAX (CLI11 refuses
// what does not fit a narrower type), FLOAT finite and within +-FLT_MAX. Also lets the
// validators attached with check() rewrite the value (check() marks them non-modifying).
void check_every_number(CLI::App& app);

}  // namespace cli
