#include "varen/model/io/zip_archive.h"

#include <zlib.h>

#include <algorithm>
#include <cerrno>
#include <climits>
#include <cstring>
#include <fstream>
#include <limits>

#include "varen/model/error.h"

namespace varen {
namespace {

constexpr std::uint32_t kLocalHeaderSignature = 0x04034b50;
constexpr std::uint32_t kCentralHeaderSignature = 0x02014b50;
constexpr std::uint32_t kEndSignature = 0x06054b50;
constexpr std::uint32_t kZip64EndSignature = 0x06064b50;
constexpr std::uint32_t kZip64LocatorSignature = 0x07064b50;
constexpr std::uint16_t kZip64ExtraId = 0x0001;
constexpr std::uint16_t kPaddingExtraId = 0x4246;  // "FB"
constexpr size_t kExtraHeaderSize = 4;
constexpr size_t kLocalHeaderSize = 30;
constexpr size_t kCentralHeaderSize = 46;
constexpr size_t kEndSize = 22;
constexpr size_t kZip64EndSize = 56;
constexpr size_t kZip64LocatorSize = 20;
constexpr size_t kMaxCommentSize = 0xFFFF;
// Deflate cannot expand data by more than 1032:1 (a 258-byte match in about two bits), so a
// member declaring more than that is corrupt or hostile; refusing it bounds every allocation.
constexpr std::uint64_t kMaxDeflateRatio = 1032;
constexpr std::uint16_t kMethodStored = 0;
constexpr std::uint16_t kMethodDeflated = 8;
constexpr std::uint16_t kFlagEncrypted = 0x0001;
constexpr std::uint16_t kFlagUtf8 = 0x0800;
constexpr std::uint16_t kDosDate1980 = (0 << 9) | (1 << 5) | 1;  // 1980-01-01, the zip epoch.

std::uint64_t load(const std::string& bytes, std::uint64_t at, int width) {
  std::uint64_t value = 0;
  for (int b = width - 1; b >= 0; --b) value = (value << 8) | static_cast<unsigned char>(bytes[at + b]);
  return value;
}

void put(std::string& out, std::uint64_t value, int width) {
  for (int b = 0; b < width; ++b) out += static_cast<char>((value >> (8 * b)) & 0xFF);
}

// True when [offset, offset + length) lies within [0, limit), without overflow.
bool fits(std::uint64_t offset, std::uint64_t length, std::uint64_t limit) {
  return offset <= limit && length <= limit - offset;
}

std::uint32_t crc_of(const char* data, std::uint64_t size) {
  uLong crc = crc32(0L, Z_NULL, 0);
  while (size > 0) {
    const auto chunk = static_cast<uInt>(std::min<std::uint64_t>(size, UINT_MAX));
    crc = crc32(crc, reinterpret_cast<const Bytef*>(data), chunk);
    data += chunk;
    size -= chunk;
  }
  return static_cast<std::uint32_t>(crc);
}

std::string quoted(const std::string& member) { return "member '" + member + "'"; }

}  // namespace

namespace {

// The whole file in one allocation of its exact size (archives reach tens of megabytes).
std::string read_whole_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) throw file_error(path, std::string("cannot open: ") + std::strerror(errno));
  const std::streamoff size = in.tellg();
  if (size < 0) throw file_error(path, "cannot determine the file size");
  std::string bytes(static_cast<size_t>(size), '\0');
  in.seekg(0);
  if (!in.read(&bytes[0], size)) throw file_error(path, "read failed");
  return bytes;
}

}  // namespace

ZipReader::ZipReader(const std::string& path) : name_(path), bytes_(read_whole_file(path)) { parse(); }

ZipReader::ZipReader(std::string bytes, const std::string& name) : name_(name), bytes_(std::move(bytes)) { parse(); }

void ZipReader::parse() {
  const std::uint64_t n = bytes_.size();
  if (n < kEndSize) throw file_error(name_, "not a zip archive (" + std::to_string(n) + " bytes, too short)");

  // The end record sits at the end, followed only by an optional comment of up to 64 KiB.
  std::uint64_t end = n;
  const std::uint64_t lowest = n - kEndSize > kMaxCommentSize ? n - kEndSize - kMaxCommentSize : 0;
  for (std::uint64_t at = n - kEndSize + 1; at-- > lowest;) {
    if (load(bytes_, at, 4) == kEndSignature && at + kEndSize + load(bytes_, at + 20, 2) <= n) {
      end = at;
      break;
    }
  }
  if (end == n) throw file_error(name_, "not a zip archive or truncated (no end-of-central-directory record)");

  std::uint64_t disk = load(bytes_, end + 4, 2);
  std::uint64_t directory_disk = load(bytes_, end + 6, 2);
  std::uint64_t count = load(bytes_, end + 10, 2);
  std::uint64_t directory_size = load(bytes_, end + 12, 4);
  std::uint64_t directory_offset = load(bytes_, end + 16, 4);
  std::uint64_t directory_limit = end;

  if (end >= kZip64LocatorSize && load(bytes_, end - kZip64LocatorSize, 4) == kZip64LocatorSignature) {
    const std::uint64_t locator = end - kZip64LocatorSize;
    const std::uint64_t record = load(bytes_, locator + 8, 8);
    if (!fits(record, kZip64EndSize, locator) || load(bytes_, record, 4) != kZip64EndSignature)
      throw file_error(name_, "corrupt zip archive (Zip64 end-of-central-directory record missing or out of range)");
    disk = load(bytes_, record + 16, 4);
    directory_disk = load(bytes_, record + 20, 4);
    count = load(bytes_, record + 32, 8);
    directory_size = load(bytes_, record + 40, 8);
    directory_offset = load(bytes_, record + 48, 8);
    directory_limit = record;
  }
  if (disk != 0 || directory_disk != 0) throw file_error(name_, "multi-disk zip archives are not supported");
  if (!fits(directory_offset, directory_size, directory_limit))
    throw file_error(name_, "corrupt or truncated zip archive (central directory of " + std::to_string(directory_size) +
                                " bytes at offset " + std::to_string(directory_offset) + " lies outside the file)");
  if (count > directory_size / kCentralHeaderSize)
    throw file_error(name_, "corrupt zip archive (" + std::to_string(count) +
                                " members declared in a central directory of " + std::to_string(directory_size) +
                                " bytes)");
  central_directory_offset_ = directory_offset;

  std::uint64_t at = directory_offset;
  const std::uint64_t directory_end = directory_offset + directory_size;
  order_.reserve(count);
  for (std::uint64_t k = 0; k < count; ++k) {
    if (!fits(at, kCentralHeaderSize, directory_end) || load(bytes_, at, 4) != kCentralHeaderSignature)
      throw file_error(name_, "corrupt zip archive (central directory entry " + std::to_string(k) + " is damaged)");
    const auto flags = static_cast<std::uint16_t>(load(bytes_, at + 8, 2));
    Entry entry;
    entry.method = static_cast<std::uint16_t>(load(bytes_, at + 10, 2));
    entry.crc32 = static_cast<std::uint32_t>(load(bytes_, at + 16, 4));
    entry.compressed_size = load(bytes_, at + 20, 4);
    entry.uncompressed_size = load(bytes_, at + 24, 4);
    const std::uint64_t name_length = load(bytes_, at + 28, 2);
    const std::uint64_t extra_length = load(bytes_, at + 30, 2);
    const std::uint64_t comment_length = load(bytes_, at + 32, 2);
    entry.local_header_offset = load(bytes_, at + 42, 4);
    const std::uint64_t record_size = kCentralHeaderSize + name_length + extra_length + comment_length;
    if (!fits(at, record_size, directory_end))
      throw file_error(
          name_, "corrupt zip archive (central directory entry " + std::to_string(k) + " overruns the directory)");
    const std::string member = bytes_.substr(at + kCentralHeaderSize, name_length);

    // Zip64 extra: 64-bit values follow, in this order, for each field whose 32-bit slot is all ones.
    std::uint64_t extra = at + kCentralHeaderSize + name_length;
    const std::uint64_t extra_end = extra + extra_length;
    while (extra + 4 <= extra_end) {
      const std::uint64_t id = load(bytes_, extra, 2);
      const std::uint64_t size = load(bytes_, extra + 2, 2);
      if (!fits(extra + 4, size, extra_end))
        throw file_error(name_, quoted(member) + ": corrupt extra field in the central directory");
      if (id == kZip64ExtraId) {
        std::uint64_t field = extra + 4;
        for (std::uint64_t* slot : {&entry.uncompressed_size, &entry.compressed_size, &entry.local_header_offset}) {
          if (*slot != 0xFFFFFFFFu) continue;
          if (field + 8 > extra + 4 + size) throw file_error(name_, quoted(member) + ": Zip64 extra field too short");
          *slot = load(bytes_, field, 8);
          field += 8;
        }
      }
      extra += 4 + size;
    }

    if (flags & kFlagEncrypted) throw file_error(name_, quoted(member) + ": encrypted members are not supported");
    if (!fits(entry.local_header_offset, kLocalHeaderSize, directory_offset) ||
        entry.compressed_size > directory_offset - entry.local_header_offset - kLocalHeaderSize)
      throw file_error(name_, quoted(member) + ": declares " + std::to_string(entry.compressed_size) +
                                  " compressed bytes at offset " + std::to_string(entry.local_header_offset) +
                                  ", more than the archive holds (truncated or corrupt)");
    if (entry.method == kMethodStored && entry.uncompressed_size != entry.compressed_size)
      throw file_error(name_, quoted(member) + ": stored member declares " + std::to_string(entry.uncompressed_size) +
                                  " bytes but holds " + std::to_string(entry.compressed_size));
    if (entry.method == kMethodDeflated && entry.uncompressed_size > kMaxDeflateRatio * entry.compressed_size + 1024)
      throw file_error(name_, quoted(member) + ": declares an uncompressed size of " +
                                  std::to_string(entry.uncompressed_size) + " bytes, impossible for " +
                                  std::to_string(entry.compressed_size) + " deflated bytes");
    // The local header must repeat the name: this catches damage to either copy of the name,
    // also for members that are never read.
    if (load(bytes_, entry.local_header_offset, 4) != kLocalHeaderSignature ||
        load(bytes_, entry.local_header_offset + 26, 2) != name_length ||
        !fits(entry.local_header_offset + kLocalHeaderSize, name_length, directory_offset) ||
        bytes_.compare(entry.local_header_offset + kLocalHeaderSize, name_length, member) != 0)
      throw file_error(name_,
                       quoted(member) + ": the local header does not match the central directory (corrupt archive)");
    if (!entries_.emplace(member, entry).second)
      throw file_error(name_, quoted(member) + " appears twice in the archive");
    order_.push_back(member);
    at += record_size;
  }
}

std::vector<std::string> ZipReader::members() const { return order_; }

bool ZipReader::contains(const std::string& member) const { return entries_.count(member) > 0; }

const ZipReader::Entry& ZipReader::entry(const std::string& member) const {
  auto found = entries_.find(member);
  if (found == entries_.end()) {
    std::string known;
    for (size_t k = 0; k < order_.size() && k < 12; ++k) known += (k ? ", " : "") + order_[k];
    if (order_.size() > 12) known += ", ...";
    throw file_error(name_, "no " + quoted(member) + " in the archive (members: " + known + ")");
  }
  return found->second;
}

std::uint64_t ZipReader::size(const std::string& member) const { return entry(member).uncompressed_size; }

std::string ZipReader::read(const std::string& member) const {
  const Entry& e = entry(member);
  const std::uint64_t header = e.local_header_offset;
  if (load(bytes_, header, 4) != kLocalHeaderSignature)
    throw file_error(name_,
                     quoted(member) + ": corrupt archive (no local header at offset " + std::to_string(header) + ")");
  const std::uint64_t name_length = load(bytes_, header + 26, 2);
  const std::uint64_t extra_length = load(bytes_, header + 28, 2);
  const std::uint64_t data = header + kLocalHeaderSize + name_length + extra_length;
  if (!fits(header + kLocalHeaderSize, name_length + extra_length + e.compressed_size, central_directory_offset_))
    throw file_error(name_, quoted(member) + ": member data runs past the central directory (truncated or corrupt)");
  if (bytes_.compare(header + kLocalHeaderSize, name_length, member) != 0)
    throw file_error(name_, quoted(member) + ": local header names a different member (corrupt archive)");

  std::string out;
  if (e.method == kMethodStored) {
    out = bytes_.substr(data, e.compressed_size);
  } else if (e.method == kMethodDeflated) {
    z_stream stream{};
    if (inflateInit2(&stream, -MAX_WBITS) != Z_OK) throw file_error(name_, quoted(member) + ": cannot initialise zlib");
    // Grow the output as data really arrives instead of trusting the declared size up front;
    // one byte beyond the declared size is room to notice a stream that runs longer.
    const std::uint64_t capacity = e.uncompressed_size + 1;
    out.resize(static_cast<size_t>(
        std::min<std::uint64_t>(capacity, std::max<std::uint64_t>(8 * e.compressed_size, 16 << 20))));
    const char* next_in = bytes_.data() + data;
    std::uint64_t remaining_in = e.compressed_size;
    std::uint64_t produced = 0;
    int status = Z_OK;
    while (status != Z_STREAM_END) {
      if (produced == out.size()) {
        if (out.size() >= capacity) break;
        out.resize(static_cast<size_t>(std::min<std::uint64_t>(capacity, 2 * out.size())));
      }
      if (stream.avail_in == 0 && remaining_in > 0) {
        stream.avail_in = static_cast<uInt>(std::min<std::uint64_t>(remaining_in, UINT_MAX));
        stream.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(next_in));
        next_in += stream.avail_in;
        remaining_in -= stream.avail_in;
      }
      const auto room = static_cast<uInt>(std::min<std::uint64_t>(out.size() - produced, UINT_MAX));
      stream.avail_out = room;
      stream.next_out = reinterpret_cast<Bytef*>(&out[produced]);
      status = inflate(&stream, Z_NO_FLUSH);
      produced += room - stream.avail_out;
      // Z_BUF_ERROR with input left to give only means "feed me"; without it the stream is cut short.
      if (status == Z_BUF_ERROR && stream.avail_in == 0 && remaining_in == 0) break;
      if (status != Z_OK && status != Z_STREAM_END && status != Z_BUF_ERROR) break;
    }
    const bool complete = status == Z_STREAM_END;
    const std::string reason = stream.msg ? stream.msg : "";
    inflateEnd(&stream);
    if (!complete)
      throw file_error(name_, quoted(member) + ": corrupt deflate data" + (reason.empty() ? "" : " (" + reason + ")") +
                                  " after " + std::to_string(produced) + " of " + std::to_string(e.uncompressed_size) +
                                  " bytes");
    if (produced != e.uncompressed_size)
      throw file_error(name_, quoted(member) + ": inflates to " + std::to_string(produced) +
                                  " bytes, the directory declares " + std::to_string(e.uncompressed_size));
    out.resize(static_cast<size_t>(produced));
  } else {
    throw file_error(name_, quoted(member) + ": compression method " + std::to_string(e.method) +
                                " is not supported (only stored and deflated)");
  }
  const std::uint32_t crc = crc_of(out.data(), out.size());
  if (crc != e.crc32) throw file_error(name_, quoted(member) + ": CRC mismatch (corrupt archive)");
  return out;
}

void ZipWriter::add(const std::string& member, const std::string& bytes, bool deflate, double min_saving) {
  append(member, bytes, deflate, min_saving, 1);
}

void ZipWriter::add_aligned(const std::string& member, const std::string& bytes, std::size_t alignment) {
  if (alignment == 0 || (alignment & (alignment - 1)) != 0 || alignment > 0x8000)
    throw Error("zip member '" + member + "': alignment " + std::to_string(alignment) +
                " is not a power of two up to 32768");
  append(member, bytes, false, 0.0, alignment);
}

void ZipWriter::append(const std::string& member, const std::string& bytes, bool deflate, double min_saving,
                       std::size_t alignment) {
  if (member.empty() || member.size() > 0xFFFF) throw Error("zip member name must have 1..65535 bytes");
  if (!names_.insert(member).second) throw Error("zip member '" + member + "' added twice");
  if (count_ + 1 >= 0xFFFF || bytes.size() >= 0xFFFFFFFFu || out_.size() >= 0xFFFFFFFFu)
    throw Error("zip archive too large for the writer (needs Zip64): member '" + member + "'");

  std::string payload;
  if (deflate) {
    z_stream stream{};
    if (deflateInit2(&stream, Z_DEFAULT_COMPRESSION, Z_DEFLATED, -MAX_WBITS, 8, Z_DEFAULT_STRATEGY) != Z_OK)
      throw Error("cannot initialise zlib for member '" + member + "'");
    payload.resize(deflateBound(&stream, static_cast<uLong>(bytes.size())));
    stream.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(bytes.data()));
    stream.avail_in = static_cast<uInt>(bytes.size());
    stream.next_out = reinterpret_cast<Bytef*>(&payload[0]);
    stream.avail_out = static_cast<uInt>(payload.size());
    const int status = ::deflate(&stream, Z_FINISH);
    payload.resize(stream.total_out);
    deflateEnd(&stream);
    if (status != Z_STREAM_END) throw Error("zlib failed to deflate member '" + member + "'");
    if (min_saving > 0.0 &&
        static_cast<double>(payload.size()) > (1.0 - min_saving) * static_cast<double>(bytes.size()))
      deflate = false;
  }
  if (!deflate) payload = bytes;
  if (payload.size() >= 0xFFFFFFFFu ||
      out_.size() + kLocalHeaderSize + member.size() + kExtraHeaderSize + alignment + payload.size() >= 0xFFFFFFFFu)
    throw Error("zip archive too large for the writer (needs Zip64): member '" + member + "'");

  const bool ascii =
      std::all_of(member.begin(), member.end(), [](char c) { return static_cast<unsigned char>(c) < 0x80; });
  const std::uint16_t flags = ascii ? 0 : kFlagUtf8;
  const std::uint16_t method = deflate ? kMethodDeflated : kMethodStored;
  const std::uint32_t crc = crc_of(bytes.data(), bytes.size());
  const std::uint64_t offset = out_.size();
  // The padding extra field (id 'FB', as PyTorch's writer names it) needs 4 header bytes.
  std::size_t padding = 0;
  if (alignment > 1) {
    const std::uint64_t data_at = offset + kLocalHeaderSize + member.size() + kExtraHeaderSize;
    padding = kExtraHeaderSize + static_cast<std::size_t>((alignment - data_at % alignment) % alignment);
  }

  put(out_, kLocalHeaderSignature, 4);
  put(out_, 20, 2);  // version needed: 2.0 (deflate)
  put(out_, flags, 2);
  put(out_, method, 2);
  put(out_, 0, 2);  // time 00:00:00
  put(out_, kDosDate1980, 2);
  put(out_, crc, 4);
  put(out_, payload.size(), 4);
  put(out_, bytes.size(), 4);
  put(out_, member.size(), 2);
  put(out_, padding, 2);  // extra length
  out_ += member;
  if (padding > 0) {
    put(out_, kPaddingExtraId, 2);
    put(out_, padding - kExtraHeaderSize, 2);
    out_.append(padding - kExtraHeaderSize, 'Z');
  }
  out_ += payload;

  put(central_, kCentralHeaderSignature, 4);
  put(central_, (3 << 8) | 20, 2);  // made by: Unix, spec 2.0, so unzip honours the permissions below
  put(central_, 20, 2);
  put(central_, flags, 2);
  put(central_, method, 2);
  put(central_, 0, 2);
  put(central_, kDosDate1980, 2);
  put(central_, crc, 4);
  put(central_, payload.size(), 4);
  put(central_, bytes.size(), 4);
  put(central_, member.size(), 2);
  put(central_, 0, 2);                             // extra length
  put(central_, 0, 2);                             // comment length
  put(central_, 0, 2);                             // disk
  put(central_, 0, 2);                             // internal attributes
  put(central_, std::uint64_t{0100644} << 16, 4);  // regular file, rw-r--r--
  put(central_, offset, 4);
  central_ += member;
  ++count_;
}

std::string ZipWriter::finish() const {
  if (out_.size() + central_.size() >= 0xFFFFFFFFu) throw Error("zip archive too large for the writer (needs Zip64)");
  std::string archive = out_ + central_;
  put(archive, kEndSignature, 4);
  put(archive, 0, 2);
  put(archive, 0, 2);
  put(archive, count_, 2);
  put(archive, count_, 2);
  put(archive, central_.size(), 4);
  put(archive, out_.size(), 4);
  put(archive, 0, 2);
  return archive;
}

}  // namespace varen
