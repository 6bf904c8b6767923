// Checksummed binary streams for run checkpoints, written atomically.
//
//   agent::Writer w;                       // buffers in memory? no: streams to NAME.tmp
//   w.open("runs/x/checkpoint.bin");       // writes to checkpoint.bin.tmp
//   w.pod(step);  w.bytes(p, n);  w.section_end();   // XXH64 of the section follows it
//   w.commit();                            // fsync-free rename onto the final name
//
//   agent::Reader r("runs/x/checkpoint.bin");
//   r.pod(&step);  r.bytes(p, n);  r.section_end();  // throws on checksum mismatch
//
// Errors (missing file, short read, checksum) throw agent::FormatError with one line.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <type_traits>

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
  void commit();       // closes and renames NAME.tmp -> NAME

 private:
  std::FILE* f_ = nullptr;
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
  const std::string& path() const { return path_; }

 private:
  std::FILE* f_ = nullptr;
  std::string path_;
  engine::Hasher h_;
};

// Writes text to NAME.tmp and renames it onto NAME.
void write_file_atomic(const std::string& path, const std::string& text);

}  // namespace agent
