#pragma once
// Reading and writing zip archives (stored and deflated members, zlib), as .npz files and
// PyTorch checkpoints use them. Only what those files need: no encryption, no multi-disk.
// Zip64 extra fields and end-of-central-directory records are read (NumPy marks its members
// Zip64; archives over 4 GiB need them). The writer never needs Zip64 for the toolkit's files
// and refuses an archive that would (a member or the archive of 4 GiB or more, 65535 members).

#include <cstdint>
#include <map>
#include <set>
#include <string>
#include <vector>

namespace varen {

class ZipReader {
 public:
  // Reads the central directory of the archive at `path`. Throws varen::Error naming the file
  // when it is missing, truncated or not a zip archive, or when a member declares sizes or an
  // offset the file cannot hold (checked before anything is allocated for the member).
  explicit ZipReader(const std::string& path);
  // Same, from bytes already in memory; `name` is used in error messages.
  ZipReader(std::string bytes, const std::string& name);

  const std::string& name() const { return name_; }
  // Member names in archive order.
  std::vector<std::string> members() const;
  bool contains(const std::string& member) const;
  // The declared uncompressed size of `member` in bytes; throws varen::Error when it is absent.
  std::uint64_t size(const std::string& member) const;
  // The uncompressed bytes of `member`; throws varen::Error naming the archive and member when
  // it is absent, corrupt (CRC mismatch, bad deflate stream, local header that disagrees with
  // the central directory) or uses an unsupported compression method.
  std::string read(const std::string& member) const;

 private:
  struct Entry {
    std::uint64_t local_header_offset = 0;
    std::uint64_t compressed_size = 0;
    std::uint64_t uncompressed_size = 0;
    std::uint32_t crc32 = 0;
    std::uint16_t method = 0;
  };
  void parse();
  const Entry& entry(const std::string& member) const;

  std::string name_;
  std::string bytes_;
  std::uint64_t central_directory_offset_ = 0;
  std::vector<std::string> order_;
  std::map<std::string, Entry> entries_;
};

// Builds an archive in memory; `finish()` returns its bytes (write them with write_file_atomically).
// Output is deterministic: fixed timestamps (1980-01-01 00:00), members in the order added,
// deflate at zlib's default level. Throws varen::Error on a duplicate or empty member name and
// when the archive would need Zip64.
class ZipWriter {
 public:
  // Appends a member. With `deflate`, the member is stored instead when deflating does not shrink
  // it by at least the fraction `min_saving` (0: keep any deflate result; 0.25: keep it only when
  // it saves a quarter), which keeps near-incompressible float data cheap to read.
  void add(const std::string& member, const std::string& bytes, bool deflate = true, double min_saving = 0.0);
  // Appends a stored member whose data starts at a multiple of `alignment` bytes (a power of two)
  // from the start of the archive, padded by an extra field in its local header as torch.save
  // pads its storages, so a reader may map the data in place.
  void add_aligned(const std::string& member, const std::string& bytes, std::size_t alignment);
  std::string finish() const;

 private:
  void append(const std::string& member, const std::string& bytes, bool deflate, double min_saving,
              std::size_t alignment);

  std::string out_;
  std::string central_;
  std::uint64_t count_ = 0;
  std::set<std::string> names_;
};

}  // namespace varen
