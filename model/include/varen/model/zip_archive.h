#pragma once
// Reading and writing zip archives (stored and deflated members, zlib), as .npz files and
// PyTorch checkpoints use them. Only what those files need: no encryption, no multi-disk.
// Zip64 records are read (NumPy writes them for large members).

#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace varen {

class ZipReader {
 public:
  // Reads the central directory of the archive at `path`. Throws varen::Error naming the file
  // when it is missing, truncated or not a zip archive.
  explicit ZipReader(const std::string& path);
  // Same, from bytes already in memory; `name` is used in error messages.
  ZipReader(std::string bytes, const std::string& name);

  const std::string& name() const { return name_; }
  // Member names in archive order.
  std::vector<std::string> members() const;
  bool contains(const std::string& member) const;
  // The uncompressed bytes of `member`; throws varen::Error naming the archive and member when
  // it is absent, corrupt (CRC mismatch, bad deflate stream) or declares an absurd size.
  std::string read(const std::string& member) const;

 private:
  struct Entry {
    std::uint64_t local_header_offset = 0;
    std::uint64_t compressed_size = 0;
    std::uint64_t uncompressed_size = 0;
    std::uint32_t crc32 = 0;
    std::uint16_t method = 0;
  };
  std::string name_;
  std::string bytes_;
  std::vector<std::string> order_;
  std::map<std::string, Entry> entries_;
};

// Builds an archive in memory; `finish()` returns its bytes (write them with write_file_atomically).
// Output is deterministic: fixed timestamps, members in the order added.
class ZipWriter {
 public:
  void add(const std::string& member, const std::string& bytes, bool deflate = true);
  std::string finish();

 private:
  std::string out_;
  std::string central_;
  std::uint64_t count_ = 0;
};

}  // namespace varen
