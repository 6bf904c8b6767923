#include "agent/serialize.h"

#include <cstdio>

namespace agent {

Writer::~Writer() = default;  // an uncommitted AtomicFile removes NAME.tmp

void Writer::open(const std::string& path) {
  path_ = path;
  try {
    f_ = std::make_unique<engine::AtomicFile>(path);
  } catch (const engine::IoError& e) {
    throw FormatError(e.what());
  }
  h_ = engine::Hasher();
}

void Writer::bytes(const void* p, std::size_t n) {
  if (n == 0) return;
  try {
    f_->write(p, n);
  } catch (const engine::IoError& e) {
    throw FormatError(e.what());
  }
  h_.add(p, n);
}

void Writer::str(const std::string& s) {
  pod(static_cast<std::uint32_t>(s.size()));
  bytes(s.data(), s.size());
}

void Writer::section_end() {
  const std::uint64_t sum = h_.finish();
  bytes(&sum, sizeof sum);
  h_ = engine::Hasher();
}

void Writer::commit() {
  try {
    f_->commit();
  } catch (const engine::IoError& e) {
    f_.reset();
    throw FormatError(e.what());
  }
  f_.reset();
}

Reader::Reader(const std::string& path) : path_(path) {
  std::string err;
  if (!engine::regular_file_size(path, &size_, &err)) throw FormatError(err);
  f_ = std::fopen(path.c_str(), "rb");
  if (f_ == nullptr) throw FormatError("cannot open " + path);
}

Reader::~Reader() {
  if (f_ != nullptr) std::fclose(f_);
}

void Reader::bytes(void* p, std::size_t n) {
  if (n == 0) return;
  if (n > remaining() || std::fread(p, 1, n, f_) != n)
    throw FormatError(path_ + ": truncated file");
  pos_ += n;
  h_.add(p, n);
}

std::string Reader::str(std::size_t max_len) {
  std::uint32_t n = 0;
  pod(&n);
  if (n > max_len || n > remaining()) throw FormatError(path_ + ": malformed string length");
  std::string s(n, '\0');
  bytes(s.data(), n);
  return s;
}

void Reader::section_end() {
  const std::uint64_t want = h_.finish();
  std::uint64_t got = 0;
  if (sizeof got > remaining() || std::fread(&got, 1, sizeof got, f_) != sizeof got)
    throw FormatError(path_ + ": truncated file");
  pos_ += sizeof got;
  if (got != want) throw FormatError(path_ + ": checksum mismatch (corrupt file)");
  h_ = engine::Hasher();
}

void Reader::check_count(const char* what, std::uint64_t v, std::uint64_t cap,
                         std::uint64_t item_bytes) const {
  if (v > cap)
    throw FormatError(path_ + ": " + what + " " + std::to_string(v) + " over its cap " +
                      std::to_string(cap));
  if (item_bytes > 0 && v > remaining() / item_bytes)
    throw FormatError(path_ + ": " + what + " " + std::to_string(v) +
                      " larger than the file can hold");
}

void Reader::expect_end() const {
  if (remaining() != 0)
    throw FormatError(path_ + ": " + std::to_string(remaining()) +
                      " trailing bytes after the last section");
}

}  // namespace agent
