// Scratch paths of the fuzz targets that go through files: one per process, on tmpfs when
// there is one (every input is written to a file, and fsync is slow on disk).
//
//   static const std::string dir = fuzz_scratch::path("loadkit_ckpt_fuzz");
//   // -> $TMPDIR, else /dev/shm, else /tmp, + "/loadkit_ckpt_fuzz.<pid>"
//
// A run that is killed (a timeout, ^C, a CI stop) never reaches its exit handler and leaves
// its scratch behind; in /dev/shm that is RAM. So path() first removes the entries
// BASE/PREFIX.<pid> whose process no longer exists. A live process's entry is never touched.
#pragma once

#include <signal.h>
#include <sys/types.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <system_error>
#include <vector>

namespace fuzz_scratch {

inline std::string base_dir() {
  const char* t = std::getenv("TMPDIR");
  if (t != nullptr) return t;
  return std::filesystem::is_directory("/dev/shm") ? "/dev/shm" : "/tmp";
}

// The pid of an entry named PREFIX.<digits>, or -1.
inline long owner_pid(const std::string& name, const std::string& prefix) {
  if (name.size() <= prefix.size() + 1 || name.compare(0, prefix.size(), prefix) != 0 ||
      name[prefix.size()] != '.')
    return -1;
  const std::string digits = name.substr(prefix.size() + 1);
  if (digits.size() > 9 || digits.find_first_not_of("0123456789") != std::string::npos) return -1;
  return std::stol(digits);
}

// Removes BASE/PREFIX.<pid> for every pid without a process (kill(pid, 0) fails with ESRCH).
inline void remove_stale(const std::string& base, const std::string& prefix) {
  namespace fs = std::filesystem;
  std::error_code ec;
  std::vector<fs::path> stale;
  for (fs::directory_iterator it(base, ec), end; !ec && it != end; it.increment(ec)) {
    const long pid = owner_pid(it->path().filename().string(), prefix);
    if (pid <= 0 || pid == static_cast<long>(::getpid())) continue;
    if (::kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH) stale.push_back(it->path());
  }
  for (const fs::path& p : stale) fs::remove_all(p, ec);  // best effort: scratch only
}

inline std::string path(const std::string& prefix) {
  const std::string base = base_dir();
  remove_stale(base, prefix);
  return base + "/" + prefix + "." + std::to_string(::getpid());
}

}  // namespace fuzz_scratch
