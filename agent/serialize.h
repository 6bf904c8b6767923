// Checksummed binary streams for run checkpoints and datasets, written atomically.
//
//   agent::Writer w;                       // streams to NAME.tmp (engine::AtomicFile)
//   w.open("runs/x/checkpoint.bin");
//   w.pod(step);  w.bytes(p, n);  w.section_end();   // XXH64 of the section follows it
//   w.commit();                            // flush, fsync, rename onto the final name
//
//   agent::Reader r("runs/x/checkpoint.bin");        // regular files only
//   r.pod(&step);  r.bytes(p, n);  r.section_end();  // throws on checksum mismatch
//   std::uint64_t n = r.count<std::uint64_t>("frames", kCap, kFrameBytes);  // before sizing
//   r.expect_end();                                  // trailing bytes are refused
//
// Errors (missing file, short read, checksum, a count over its cap or over what the file
// can hold) throw agent::FormatError with one line naming the file.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <stdexcept>
#include <string>
#include <type_traits>

#include "engine/binary_io.h"
#include "engine/hash.h"

namespace agent {

class FormatError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class Writer {
 public:
  Writer() = default;
  ~Writer();
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;
  void open(const std::string& path);
  void bytes(const void* p, std::size_t n);
  template <class T>
  void pod(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>, "plain data only");
    bytes(&v, sizeof(T));
  }
  void str(const std::string& s);
  void section_end();  // appends the XXH64 of everything since the last section end
  void commit();       // flushes, fsyncs and renames NAME.tmp -> NAME

 private:
  std::unique_ptr<engine::AtomicFile> f_;
  std::string path_;
  engine::Hasher h_;
};

class Reader {
 public:
  explicit Reader(const std::string& path);
  ~Reader();
  Reader(const Reader&) = delete;
  Reader& operator=(const Reader&) = delete;
  void bytes(void* p, std::size_t n);
  template <class T>
  void pod(T* v) {
    static_assert(std::is_trivially_copyable_v<T>, "plain data only");
    bytes(v, sizeof(T));
  }
  std::string str(std::size_t max_len = 4096);
  void section_end();
  // Reads a count and refuses it (FormatError naming `what`) over `cap` or when `count *
  // item_bytes` exceeds the bytes left in the file: check before anything is allocated.
  template <class T>
  T count(const char* what, std::uint64_t cap, std::uint64_t item_bytes) {
    static_assert(std::is_unsigned_v<T>, "counts are unsigned");
    T v = 0;
    pod(&v);
    check_count(what, v, cap, item_bytes);
    return v;
  }
  void check_count(const char* what, std::uint64_t v, std::uint64_t cap,
                   std::uint64_t item_bytes) const;
  std::uint64_t remaining() const { return size_ - pos_; }
  void expect_end() const;  // throws when bytes follow the last section
  const std::string& path() const { return path_; }

 private:
  std::FILE* f_ = nullptr;
  std::string path_;
  std::uint64_t size_ = 0, pos_ = 0;
  engine::Hasher h_;
};

// Text and byte files go through the one atomic writer (tmp + fsync + rename).
using engine::write_file_atomic;

}  // namespace agent
