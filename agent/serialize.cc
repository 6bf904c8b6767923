#include "agent/serialize.h"

#include <cstdio>

namespace agent {

Writer::~Writer() {
  if (f_ != nullptr) {
    std::fclose(f_);
    std::remove((path_ + ".tmp").c_str());
  }
}

void Writer::open(const std::string& path) {
  path_ = path;
  f_ = std::fopen((path + ".tmp").c_str(), "wb");
  if (f_ == nullptr) throw FormatError("cannot write " + path + ".tmp");
  h_ = engine::Hasher();
}

void Writer::bytes(const void* p, std::size_t n) {
  if (n == 0) return;
  if (std::fwrite(p, 1, n, f_) != n) throw FormatError("short write to " + path_ + ".tmp");
  h_.add(p, n);
}

void Writer::str(const std::string& s) {
  pod(static_cast<std::uint32_t>(s.size()));
  bytes(s.data(), s.size());
}

void Writer::section_end() {
  const std::uint64_t sum = h_.finish();
  if (std::fwrite(&sum, 1, sizeof sum, f_) != sizeof sum)
    throw FormatError("short write to " + path_ + ".tmp");
  h_ = engine::Hasher();
}

void Writer::commit() {
  const bool ok = std::fflush(f_) == 0;
  std::fclose(f_);
  f_ = nullptr;
  if (!ok || std::rename((path_ + ".tmp").c_str(), path_.c_str()) != 0)
    throw FormatError("cannot rename " + path_ + ".tmp onto " + path_);
}

Reader::Reader(const std::string& path) : path_(path) {
  f_ = std::fopen(path.c_str(), "rb");
  if (f_ == nullptr) throw FormatError("cannot open " + path);
}

Reader::~Reader() {
  if (f_ != nullptr) std::fclose(f_);
}

void Reader::bytes(void* p, std::size_t n) {
  if (n == 0) return;
  if (std::fread(p, 1, n, f_) != n) throw FormatError(path_ + ": truncated file");
  h_.add(p, n);
}

std::string Reader::str(std::size_t max_len) {
  std::uint32_t n = 0;
  pod(&n);
  if (n > max_len) throw FormatError(path_ + ": malformed string length");
  std::string s(n, '\0');
  bytes(s.data(), n);
  return s;
}

void Reader::section_end() {
  const std::uint64_t want = h_.finish();
  std::uint64_t got = 0;
  if (std::fread(&got, 1, sizeof got, f_) != sizeof got)
    throw FormatError(path_ + ": truncated file");
  if (got != want) throw FormatError(path_ + ": checksum mismatch (corrupt file)");
  h_ = engine::Hasher();
}

void write_file_atomic(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp";
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  if (f == nullptr) throw FormatError("cannot write " + tmp);
  const bool ok = std::fwrite(text.data(), 1, text.size(), f) == text.size();
  if (std::fclose(f) != 0 || !ok) throw FormatError("short write to " + tmp);
  if (std::rename(tmp.c_str(), path.c_str()) != 0)
    throw FormatError("cannot rename " + tmp + " onto " + path);
}

}  // namespace agent
