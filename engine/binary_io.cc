#include "engine/binary_io.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>

namespace engine {

namespace {

std::string errno_text() {
  return std::strerror(errno);
}

bool bad(std::string* err, const std::string& why) {
  if (err != nullptr) *err = why;
  return false;
}

// The directory part of a path ("." when there is none), for the fsync after a rename.
std::string parent_dir(const std::string& path) {
  const std::size_t slash = path.find_last_of('/');
  if (slash == std::string::npos) return ".";
  return slash == 0 ? "/" : path.substr(0, slash);
}

}  // namespace

AtomicFile::AtomicFile(const std::string& path) : path_(path), tmp_(path + ".tmp") {
  if (path.empty() || path.back() == '/')
    throw IoError("cannot write '" + path + "': no file name");
  f_ = std::fopen(tmp_.c_str(), "wb");
  if (f_ == nullptr) throw IoError("cannot write " + tmp_ + ": " + errno_text());
}

AtomicFile::~AtomicFile() {
  if (f_ != nullptr) {
    std::fclose(f_);
    std::remove(tmp_.c_str());
  }
}

void AtomicFile::fail(const std::string& why) {
  if (f_ != nullptr) std::fclose(f_);
  f_ = nullptr;
  std::remove(tmp_.c_str());
  throw IoError(why);
}

void AtomicFile::write(const void* p, std::size_t n) {
  if (f_ == nullptr) throw IoError("write to " + tmp_ + " after commit");
  if (n == 0) return;
  if (std::fwrite(p, 1, n, f_) != n) fail("short write to " + tmp_ + ": " + errno_text());
}

void AtomicFile::commit() {
  if (f_ == nullptr) throw IoError("commit of " + tmp_ + " twice");
  // the data must be on disk before the name points at it, or a crash can leave PATH empty
  if (std::fflush(f_) != 0 || ::fsync(fileno(f_)) != 0)
    fail("cannot flush " + tmp_ + ": " + errno_text());
  const int closed = std::fclose(f_);
  f_ = nullptr;
  if (closed != 0) {
    std::remove(tmp_.c_str());
    throw IoError("cannot close " + tmp_ + ": " + errno_text());
  }
  if (std::rename(tmp_.c_str(), path_.c_str()) != 0) {
    const std::string why = errno_text();
    std::remove(tmp_.c_str());
    throw IoError("cannot rename " + tmp_ + " onto " + path_ + ": " + why);
  }
  // best effort: make the rename itself durable
  const int dir = ::open(parent_dir(path_).c_str(), O_RDONLY | O_DIRECTORY);
  if (dir >= 0) {
    (void)::fsync(dir);
    ::close(dir);
  }
}

void write_file_atomic(const std::string& path, const void* data, std::size_t size) {
  AtomicFile f(path);
  f.write(data, size);
  f.commit();
}

bool regular_file_size(const std::string& path, std::uint64_t* size, std::string* err) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return bad(err, "cannot open " + path + ": " + errno_text());
  if (!S_ISREG(st.st_mode)) return bad(err, path + " is not a regular file");
  *size = static_cast<std::uint64_t>(st.st_size);
  return true;
}

bool read_file_capped(const std::string& path, std::uint64_t cap, std::vector<std::uint8_t>* out,
                      std::string* err) {
  std::uint64_t size = 0;
  if (!regular_file_size(path, &size, err)) return false;
  if (size > cap)
    return bad(err, path + " is " + std::to_string(size) + " bytes, over the " +
                        std::to_string(cap) + "-byte cap for this kind of file");
  // O_NONBLOCK: should the path be swapped for a FIFO after the stat, open does not hang
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) return bad(err, "cannot open " + path + ": " + errno_text());
  struct stat st {};
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    ::close(fd);
    return bad(err, path + " is not a regular file");
  }
  // read at most cap + 1 bytes: a file that grew past the cap since the stat is refused too
  out->assign(static_cast<std::size_t>(size), 0);
  std::size_t got = 0;
  for (;;) {
    if (got == out->size()) {
      if (out->size() > cap) break;
      out->resize(static_cast<std::size_t>(std::min<std::uint64_t>(cap + 1, got + 65536)));
    }
    const ::ssize_t k = ::read(fd, out->data() + got, out->size() - got);
    if (k < 0) {
      if (errno == EINTR) continue;
      ::close(fd);
      return bad(err, "cannot read " + path + ": " + errno_text());
    }
    if (k == 0) break;
    got += static_cast<std::size_t>(k);
  }
  ::close(fd);
  out->resize(got);
  if (got > cap) return bad(err, path + " grew over the " + std::to_string(cap) + "-byte cap");
  return true;
}

bool read_text_capped(const std::string& path, std::uint64_t cap, std::string* out,
                      std::string* err) {
  std::vector<std::uint8_t> bytes;
  if (!read_file_capped(path, cap, &bytes, err)) return false;
  out->assign(bytes.begin(), bytes.end());
  return true;
}

}  // namespace engine
