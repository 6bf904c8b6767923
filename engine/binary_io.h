// The one binary I/O layer: byte buffers written and read in a fixed little-endian layout,
// files written atomically, files read with a size cap.
//
//   std::vector<std::uint8_t> out;
//   engine::ByteWriter w{out};  w.pod(count);  w.bytes(p, n);
//   engine::write_file_atomic("runs/x/data.bin", out);   // PATH.tmp, fsync, rename
//
//   std::vector<std::uint8_t> in;  std::string err;
//   if (!engine::read_file_capped("runs/x/data.bin", kMaxBytes, &in, &err)) ...  // one line
//   engine::ByteReader r{in.data(), in.size()};
//   if (!r.count(&n, kMaxItems, sizeof(Item))) ...  // n <= cap and n items fit what is left
//   r.pod(&x);  r.bytes(dst, k);  if (!r.ok) ...    // reads past the end fail, never overrun
//
//   engine::AtomicFile f("runs/x/checkpoint.bin");    // streams large files the same way
//   f.write(p, n);  f.commit();                        // an uncommitted file is removed
//
// Every writer of a file that must never be seen half-written goes through AtomicFile
// (write_file_atomic is AtomicFile in one call): the bytes go to PATH.tmp, are flushed and
// fsync'ed, then renamed onto PATH; on any failure (full disk, unwritable directory, an
// exception before commit) PATH.tmp is removed and PATH keeps its previous contents.
// Errors throw engine::IoError with one line naming the file.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

namespace engine {

class IoError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Appends plain data to a byte vector (the host is little-endian x86-64, rule 1 of the
// design's determinism list; the layout is the in-memory one).
struct ByteWriter {
  std::vector<std::uint8_t>& out;
  void bytes(const void* p, std::size_t n) {
    if (n == 0) return;
    const std::size_t at = out.size();
    out.resize(at + n);
    std::memcpy(out.data() + at, p, n);
  }
  template <class T>
  void pod(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>, "plain data only");
    bytes(&v, sizeof(T));
  }
};

// Bounds-checked reads from a byte range: a read past the end sets ok = false (sticky) and
// writes nothing, so a truncated or forged input can never make a read overrun.
struct ByteReader {
  const std::uint8_t* p;
  std::size_t n;
  std::size_t at = 0;
  bool ok = true;
  bool bytes(void* dst, std::size_t k) {
    if (!ok || k > n - at) return ok = false;
    if (k > 0) std::memcpy(dst, p + at, k);
    at += k;
    return true;
  }
  template <class T>
  bool pod(T* v) {
    static_assert(std::is_trivially_copyable_v<T>, "plain data only");
    return bytes(v, sizeof(T));
  }
  // Reads a count and checks it before anything is sized from it: at most `cap`, and
  // `count * item_bytes` no more than the bytes left (item_bytes: the least an item takes).
  template <class T>
  bool count(T* v, std::uint64_t cap, std::uint64_t item_bytes) {
    static_assert(std::is_unsigned_v<T>, "counts are unsigned");
    if (!pod(v)) return false;
    const std::uint64_t c = *v;
    if (c > cap || (item_bytes > 0 && c > remaining() / item_bytes)) return ok = false;
    return true;
  }
  std::size_t remaining() const { return n - at; }
};

// Streams bytes to PATH.tmp; commit() flushes, fsyncs and renames it onto PATH. Destroyed
// (or failed) before commit, it removes PATH.tmp.
class AtomicFile {
 public:
  explicit AtomicFile(const std::string& path);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;
  void write(const void* p, std::size_t n);
  void commit();
  const std::string& path() const { return path_; }

 private:
  void fail(const std::string& why);  // removes the tmp, throws IoError
  std::FILE* f_ = nullptr;
  std::string path_, tmp_;
};

void write_file_atomic(const std::string& path, const void* data, std::size_t size);
inline void write_file_atomic(const std::string& path, const std::vector<std::uint8_t>& bytes) {
  write_file_atomic(path, bytes.data(), bytes.size());
}
inline void write_file_atomic(const std::string& path, const std::string& text) {
  write_file_atomic(path, text.data(), text.size());
}

// Reads a whole regular file of at most `cap` bytes (symlinks are followed; a device, a
// FIFO or a directory is refused, so /dev/zero cannot be read until memory runs out). False
// + one line naming the file in *err.
bool read_file_capped(const std::string& path, std::uint64_t cap, std::vector<std::uint8_t>* out,
                      std::string* err);
bool read_text_capped(const std::string& path, std::uint64_t cap, std::string* out,
                      std::string* err);

// Size of a regular file, or false + one line (missing, not a regular file).
bool regular_file_size(const std::string& path, std::uint64_t* size, std::string* err);

}  // namespace engine
