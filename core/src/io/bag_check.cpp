// The structure check of a ROS 1 bag (bag_check.hpp). C++17, like the rest of the bag reader.
#include "bag_check.hpp"

#include <bzlib.h>
#include <roslz4/lz4s.h>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <map>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "rave/error.hpp"

namespace rave::io {

namespace {

// Record ops (the `op` header field) of format 2.0.
constexpr uint8_t kOpMessageData = 0x02;
constexpr uint8_t kOpFileHeader = 0x03;
constexpr uint8_t kOpIndexData = 0x04;
constexpr uint8_t kOpChunk = 0x05;
constexpr uint8_t kOpChunkInfo = 0x06;
constexpr uint8_t kOpConnection = 0x07;

const char* const kPointCloud2 = "sensor_msgs/PointCloud2";

uint32_t u32_at(const char* p) {
  uint32_t v;
  std::memcpy(&v, p, 4);
  return v;
}

// Bytes that records are read from: the file, or one chunk's decompressed data.
class Bytes {
 public:
  virtual ~Bytes() = default;
  virtual uint64_t size() const = 0;
  // The n bytes at pos; the caller has checked pos + n <= size().
  virtual std::string read(uint64_t pos, uint64_t n) = 0;
  // "byte 4117" or "chunk at byte 4117, byte 52 of its data", for messages.
  virtual std::string where(uint64_t pos) const = 0;
};

class FileBytes final : public Bytes {
 public:
  explicit FileBytes(const std::filesystem::path& file) : in_(file, std::ios::binary) {
    if (!in_) throw InputError(file.string() + ": expected a readable file, could not open it");
    in_.seekg(0, std::ios::end);
    size_ = static_cast<uint64_t>(in_.tellg());
    name_ = file.string();
  }
  uint64_t size() const override { return size_; }
  std::string read(uint64_t pos, uint64_t n) override {
    std::string bytes(static_cast<std::size_t>(n), '\0');
    in_.seekg(static_cast<std::streamoff>(pos));
    in_.read(bytes.data(), static_cast<std::streamsize>(n));
    if (static_cast<uint64_t>(in_.gcount()) != n) {
      throw InputError(name_ + ": " + where(pos) + ": expected " + std::to_string(n) +
                       " readable bytes, the read failed");
    }
    return bytes;
  }
  std::string where(uint64_t pos) const override { return "byte " + std::to_string(pos); }

 private:
  std::ifstream in_;
  uint64_t size_ = 0;
  std::string name_;
};

class ChunkBytes final : public Bytes {
 public:
  ChunkBytes(std::string data, uint64_t chunk_pos)
      : data_(std::move(data)), chunk_pos_(chunk_pos) {}
  uint64_t size() const override { return data_.size(); }
  std::string read(uint64_t pos, uint64_t n) override {
    return data_.substr(static_cast<std::size_t>(pos), static_cast<std::size_t>(n));
  }
  std::string where(uint64_t pos) const override {
    return "chunk at byte " + std::to_string(chunk_pos_) + ", byte " + std::to_string(pos) +
           " of its data";
  }
  const std::string& data() const { return data_; }

 private:
  std::string data_;
  uint64_t chunk_pos_;
};

// One record: header fields, then a 4-byte data length and the data.
struct Record {
  uint64_t pos = 0;
  std::map<std::string, std::string> fields;
  uint64_t data_pos = 0;
  uint32_t data_size = 0;
  uint64_t end() const { return data_pos + data_size; }
};

class Checker {
 public:
  explicit Checker(std::string file) : file_(std::move(file)) {}

  [[noreturn]] void fail(const Bytes& bytes, uint64_t pos, const std::string& what) const {
    throw InputError(file_ + ": " + bytes.where(pos) + ": " + what +
                     " (the bag is damaged or truncated)");
  }

  // Header fields: each a 4-byte length and `name=value`, filling exactly `header`. Later fields
  // replace earlier ones of the same name, as in ros::Header.
  std::map<std::string, std::string> fields(const Bytes& bytes, uint64_t pos,
                                            const std::string& header) const {
    std::map<std::string, std::string> result;
    std::size_t p = 0;
    while (p < header.size()) {
      if (header.size() - p < 4) {
        fail(bytes, pos,
             "expected a 4-byte field length, found " + std::to_string(header.size() - p) +
                 " byte(s) left of the header");
      }
      const uint32_t length = u32_at(header.data() + p);
      p += 4;
      if (length > header.size() - p) {
        fail(bytes, pos,
             "expected a header field inside the header's " + std::to_string(header.size()) +
                 " bytes, found one of " + std::to_string(length) + " bytes at its byte " +
                 std::to_string(p - 4));
      }
      const std::string field = header.substr(p, length);
      const std::size_t equals = field.find('=');
      if (equals == std::string::npos) {
        fail(bytes, pos, "expected a header field 'name=value', found one without '='");
      }
      result[field.substr(0, equals)] = field.substr(equals + 1);
      p += length;
    }
    return result;
  }

  Record record(Bytes& bytes, uint64_t pos) const {
    const uint64_t size = bytes.size();
    if (pos > size || size - pos < 4) {
      fail(bytes, pos,
           "expected a record, found the end of the data (" + std::to_string(size) + " bytes)");
    }
    const uint32_t header_size = u32_at(bytes.read(pos, 4).data());
    if (size - pos - 4 < static_cast<uint64_t>(header_size) + 4) {
      fail(bytes, pos,
           "expected a record header of " + std::to_string(header_size) +
               " bytes and a data length, found " + std::to_string(size - pos - 4) + " bytes left");
    }
    Record r;
    r.pos = pos;
    r.fields = fields(bytes, pos, bytes.read(pos + 4, header_size));
    r.data_size = u32_at(bytes.read(pos + 4 + header_size, 4).data());
    r.data_pos = pos + 8 + header_size;
    if (size - r.data_pos < r.data_size) {
      fail(bytes, pos,
           "expected " + std::to_string(r.data_size) + " bytes of record data, found " +
               std::to_string(size - r.data_pos) + " bytes left");
    }
    return r;
  }

  const std::string& field(const Bytes& bytes, const Record& r, const std::string& name) const {
    const auto it = r.fields.find(name);
    if (it == r.fields.end())
      fail(bytes, r.pos, "expected the record header field '" + name + "', found none");
    return it->second;
  }

  template <typename T>
  T number(const Bytes& bytes, const Record& r, const std::string& name) const {
    const std::string& value = field(bytes, r, name);
    if (value.size() != sizeof(T)) {
      fail(bytes, r.pos,
           "expected the header field '" + name + "' of " + std::to_string(sizeof(T)) +
               " bytes, found " + std::to_string(value.size()));
    }
    T v;
    std::memcpy(&v, value.data(), sizeof(T));
    return v;
  }

  // A record whose data is `count` entries of `entry_bytes` each, e.g. "connection counts".
  void entries(const Bytes& bytes, const Record& r, uint32_t count, uint32_t entry_bytes,
               const std::string& what) const {
    const uint64_t expected = static_cast<uint64_t>(entry_bytes) * count;
    if (r.data_size != expected) {
      fail(bytes, r.pos,
           "expected " + std::to_string(expected) + " bytes for " + std::to_string(count) + " " +
               what + ", found " + std::to_string(r.data_size));
    }
  }

  // A ros::Time (seconds, nanoseconds): ros::Time throws std::runtime_error on nanoseconds that
  // carry over a maximal second, and a bag never stores time 0 (rosbag refuses to write it).
  void time(const Bytes& bytes, uint64_t pos, uint32_t sec, uint32_t nsec,
            const std::string& what) const {
    if (nsec >= 1000000000u || (sec == 0 && nsec == 0)) {
      fail(bytes, pos,
           "expected " + what + " with nanoseconds below 1e9 and not 0, found " +
               std::to_string(sec) + " s " + std::to_string(nsec) + " ns");
    }
  }

  void time_field(const Bytes& bytes, const Record& r, const std::string& name) const {
    const std::string& value = field(bytes, r, name);
    if (value.size() != 8) {
      fail(bytes, r.pos,
           "expected the header field '" + name + "' of 8 bytes, found " +
               std::to_string(value.size()));
    }
    time(bytes, r.pos, u32_at(value.data()), u32_at(value.data() + 4), "'" + name + "'");
  }

  void op(const Bytes& bytes, const Record& r, uint8_t expected, const std::string& what) const {
    const uint8_t found = number<uint8_t>(bytes, r, "op");
    if (found != expected) {
      fail(bytes, r.pos,
           "expected " + what + " (op " + std::to_string(expected) + "), found a record of op " +
               std::to_string(found));
    }
  }

  void version(const Bytes& bytes, const Record& r) const {
    const uint32_t ver = number<uint32_t>(bytes, r, "ver");
    if (ver != 1) fail(bytes, r.pos, "expected record version 1, found " + std::to_string(ver));
  }

 private:
  std::string file_;
};

// The decompressed data of a chunk, exactly `expected` bytes. Output grows with what the stream
// really holds, so a corrupt size field costs no memory.
std::string bunzip2(const Checker& check, const Bytes& file, uint64_t pos, std::string& in,
                    uint32_t expected) {
  bz_stream stream;
  std::memset(&stream, 0, sizeof stream);
  if (BZ2_bzDecompressInit(&stream, 0, 0) != BZ_OK)
    check.fail(file, pos, "expected libbz2 to start, it did not");
  stream.next_in = in.data();
  stream.avail_in = static_cast<unsigned int>(in.size());
  std::string out(std::min<uint64_t>(expected, 1u << 16) + 1,
                  '\0');  // + 1: output beyond `expected`
  std::size_t produced = 0;
  int status = BZ_OK;
  while (status == BZ_OK) {
    if (produced == out.size()) {
      if (produced > expected) break;
      out.resize(static_cast<std::size_t>(std::min<uint64_t>(2 * static_cast<uint64_t>(out.size()),
                                                             static_cast<uint64_t>(expected) + 1)));
    }
    const unsigned int in_before = stream.avail_in;
    stream.next_out = out.data() + produced;
    stream.avail_out = static_cast<unsigned int>(out.size() - produced);
    const unsigned int out_before = stream.avail_out;
    status = BZ2_bzDecompress(&stream);
    produced = out.size() - stream.avail_out;
    if (status == BZ_OK && stream.avail_in == in_before && stream.avail_out == out_before)
      break;  // stuck: cut short
  }
  BZ2_bzDecompressEnd(&stream);
  if (status != BZ_STREAM_END && produced <= expected) {
    check.fail(file, pos,
               "expected a complete bz2 stream in the chunk, found " +
                   std::string(status == BZ_OK
                                   ? "one cut short"
                                   : "corrupt data (libbz2 error " + std::to_string(status) + ")"));
  }
  if (produced != expected) {
    check.fail(file, pos,
               "expected the chunk's " + std::to_string(expected) +
                   " bytes (its 'size') after bz2, found " +
                   (produced > expected ? "more" : std::to_string(produced)));
  }
  out.resize(produced);
  return out;
}

std::string unlz4(const Checker& check, const Bytes& file, uint64_t pos, std::string& in,
                  uint32_t expected) {
  // LZ4 expands at most 255-fold (a match's length grows by 255 per extra byte); roslz4's frame
  // adds a few bytes per block. A larger size field is corrupt; refusing it bounds the buffer.
  if (static_cast<uint64_t>(expected) > 255 * static_cast<uint64_t>(in.size()) + (1u << 16)) {
    check.fail(file, pos,
               "expected a 'size' that " + std::to_string(in.size()) +
                   " bytes of lz4 can expand to, found " + std::to_string(expected));
  }
  std::string out(expected, '\0');
  unsigned int produced = expected;
  const int status = roslz4_buffToBuffDecompress(in.data(), static_cast<unsigned int>(in.size()),
                                                 out.data(), &produced);
  if (status != ROSLZ4_OK) {
    check.fail(file, pos,
               "expected lz4 data decompressing to the chunk's " + std::to_string(expected) +
                   " bytes, found " +
                   (status == ROSLZ4_OUTPUT_SMALL
                        ? "more"
                        : "corrupt data (roslz4 error " + std::to_string(status) + ")"));
  }
  if (produced != expected) {
    check.fail(file, pos,
               "expected the chunk's " + std::to_string(expected) +
                   " bytes (its 'size') after lz4, found " + std::to_string(produced));
  }
  return out;
}

// A serialized sensor_msgs/PointCloud2 inside [p, p + size): every length field must fit in
// what is left, as the generated deserialiser resizes `fields` and `data` before reading them.
bool pointcloud2_fits(const char* p, uint64_t size) {
  uint64_t at = 0;
  const auto skip = [&](uint64_t n) {
    if (n > size - at) return false;
    at += n;
    return true;
  };
  const auto length = [&](uint64_t& n) {
    if (size - at < 4) return false;
    n = u32_at(p + at);
    at += 4;
    return true;
  };
  uint64_t n = 0;
  if (!skip(12) || !length(n) || !skip(n) || !skip(8) || !length(n))
    return false;  // header, height, width
  const uint64_t fields = n;
  if (fields > (size - at) / 13) return false;  // a PointField takes at least 13 bytes
  for (uint64_t f = 0; f < fields; ++f) {
    if (!length(n) || !skip(n) || !skip(9)) return false;  // name, offset, datatype, count
  }
  return skip(9) && length(n) && skip(n) && skip(1);  // is_bigendian, steps, data, is_dense
}

}  // namespace

namespace {

// What the file header says about the index section.
struct BagLayout {
  uint64_t index_pos = 0;
  uint32_t connection_count = 0, chunk_count = 0;
};

using ConnectionTypes = std::map<uint32_t, std::string>;          // connection id -> message type
using ChunkInfo = std::pair<uint64_t, std::set<uint32_t>>;        // chunk_pos, its connections
using IndexEntries = std::vector<std::pair<uint32_t, uint32_t>>;  // connection, offset in chunk

void check_magic(const std::filesystem::path& path, FileBytes& file, const std::string& magic) {
  const std::string start = file.read(0, std::min<uint64_t>(file.size(), magic.size()));
  if (start == magic) return;
  std::string line = start.substr(0, start.find('\n'));
  for (char& c : line) {
    if (c < 0x20 || c > 0x7e) c = '?';
  }
  throw InputError(path.string() +
                   ": expected a ROS 1 bag, format 2.0 (first line '#ROSBAG V2.0'), found '" +
                   line + "'");
}

BagLayout read_file_header(const Checker& check, FileBytes& file, uint64_t pos) {
  const Record header = check.record(file, pos);
  check.op(file, header, kOpFileHeader, "the bag's file header record");
  if (header.fields.count("encryptor") > 0) {
    check.fail(file, header.pos,
               "expected an unencrypted bag, found one encrypted with '" +
                   header.fields.at("encryptor") + "' (decrypt it with `rosbag decrypt`)");
  }
  BagLayout layout;
  layout.index_pos = check.number<uint64_t>(file, header, "index_pos");
  layout.connection_count = check.number<uint32_t>(file, header, "conn_count");
  layout.chunk_count = check.number<uint32_t>(file, header, "chunk_count");
  if (layout.index_pos == 0) {
    check.fail(file, header.pos,
               "expected an indexed bag, found index_pos 0 (a recording that was not closed; "
               "`rosbag reindex` rebuilds the index)");
  }
  // A bag without messages ends with its file header, and its index_pos is the file's size.
  if (layout.index_pos < header.end() || layout.index_pos > file.size()) {
    check.fail(file, header.pos,
               "expected index_pos between the file header's end (" + std::to_string(header.end()) +
                   ") and the file's end (" + std::to_string(file.size()) + "), found " +
                   std::to_string(layout.index_pos));
  }
  return layout;
}

// The index section's connection records, from `pos`; returns the position after them.
uint64_t read_connections(const Checker& check, FileBytes& file, uint64_t pos, uint32_t count,
                          ConnectionTypes& types) {
  for (uint32_t i = 0; i < count; ++i) {
    const Record r = check.record(file, pos);
    check.op(file, r, kOpConnection,
             "connection record " + std::to_string(i + 1) + " of " + std::to_string(count));
    const uint32_t id = check.number<uint32_t>(file, r, "conn");
    check.field(file, r, "topic");
    const auto connection_header = check.fields(file, r.pos, file.read(r.data_pos, r.data_size));
    const auto type = connection_header.find("type");
    types.emplace(id, type == connection_header.end() ? std::string() : type->second);
    pos = r.end();
  }
  return pos;
}

// The chunk info records that follow the connections.
std::vector<ChunkInfo> read_chunk_infos(const Checker& check, FileBytes& file, uint64_t pos,
                                        uint32_t count) {
  std::vector<ChunkInfo> chunks;
  for (uint32_t i = 0; i < count; ++i) {
    const Record r = check.record(file, pos);
    check.op(file, r, kOpChunkInfo,
             "chunk info record " + std::to_string(i + 1) + " of " + std::to_string(count));
    check.version(file, r);
    const uint64_t chunk_pos = check.number<uint64_t>(file, r, "chunk_pos");
    check.time_field(file, r, "start_time");
    check.time_field(file, r, "end_time");
    const uint32_t connection_count = check.number<uint32_t>(file, r, "count");
    check.entries(file, r, connection_count, 8, "connection counts");
    const std::string data = file.read(r.data_pos, r.data_size);
    std::set<uint32_t> connections;
    for (uint32_t k = 0; k < connection_count; ++k) connections.insert(u32_at(data.data() + 8 * k));
    chunks.emplace_back(chunk_pos, std::move(connections));
    pos = r.end();
  }
  return chunks;
}

// The index records after a chunk: one per connection of its chunk info.
IndexEntries read_chunk_index(const Checker& check, FileBytes& file, const Record& chunk,
                              const ChunkInfo& info, const ConnectionTypes& types) {
  IndexEntries entries;
  uint64_t at = chunk.end();
  for (std::size_t k = 0; k < info.second.size(); ++k) {
    const Record r = check.record(file, at);
    check.op(file, r, kOpIndexData,
             "index record " + std::to_string(k + 1) + " of " + std::to_string(info.second.size()) +
                 " after the chunk at byte " + std::to_string(info.first));
    check.version(file, r);
    const uint32_t connection = check.number<uint32_t>(file, r, "conn");
    const uint32_t count = check.number<uint32_t>(file, r, "count");
    if (types.count(connection) == 0) {
      check.fail(file, r.pos,
                 "expected an index of a connection the bag declares, found connection " +
                     std::to_string(connection));
    }
    check.entries(file, r, count, 12, "index entries");
    const std::string data = file.read(r.data_pos, r.data_size);
    for (uint32_t e = 0; e < count; ++e) {
      const char* entry = data.data() + 12 * static_cast<std::size_t>(e);
      check.time(file, r.pos, u32_at(entry), u32_at(entry + 4),
                 "index entry " + std::to_string(e + 1) + "'s time");
      entries.emplace_back(connection, u32_at(entry + 8));
    }
    at = r.end();
  }
  return entries;
}

// The chunk's records as stored, decompressed.
std::string chunk_data(const Checker& check, FileBytes& file, const Record& chunk) {
  const std::string compression = check.field(file, chunk, "compression");
  const uint32_t size = check.number<uint32_t>(file, chunk, "size");
  std::string stored = file.read(chunk.data_pos, chunk.data_size);
  if (compression == "none") {
    if (size != chunk.data_size) {
      check.fail(file, chunk.pos,
                 "expected an uncompressed chunk's 'size' to be its data's " +
                     std::to_string(chunk.data_size) + " bytes, found " + std::to_string(size));
    }
    return stored;
  }
  if (compression == "bz2") return bunzip2(check, file, chunk.pos, stored, size);
  if (compression == "lz4") return unlz4(check, file, chunk.pos, stored, size);
  check.fail(file, chunk.pos,
             "expected the chunk's compression none, bz2 or lz4, found '" + compression + "'");
}

// Every record inside the chunk, and that each index entry points at a message record (whose
// PointCloud2 lengths, for a cloud, fit in it).
void check_chunk_records(const Checker& check, ChunkBytes& inside, const IndexEntries& entries,
                         const ConnectionTypes& types) {
  std::map<uint64_t, std::pair<uint64_t, uint32_t>> messages;  // record start -> its data
  for (uint64_t p = 0; p < inside.size();) {
    Record r = check.record(inside, p);
    const uint8_t op = check.number<uint8_t>(inside, r, "op");
    if (op == kOpMessageData) {
      check.number<uint32_t>(inside, r, "conn");
    } else if (op != kOpConnection) {
      check.fail(
          inside, p,
          "expected a message or connection record inside a chunk, found op " + std::to_string(op));
    }
    if (op == kOpMessageData) messages.emplace(p, std::make_pair(r.data_pos, r.data_size));
    p = r.end();
  }
  for (const auto& [connection, offset] : entries) {
    const auto message = messages.find(offset);
    if (message == messages.end()) {
      check.fail(inside, offset,
                 "expected the start of a message record, where an index entry of connection " +
                     std::to_string(connection) + " points, found none");
    }
    const auto [data_pos, data_size] = message->second;
    if (types.at(connection) == kPointCloud2 &&
        !pointcloud2_fits(inside.data().data() + data_pos, data_size)) {
      check.fail(inside, offset,
                 "expected a " + std::string(kPointCloud2) + " whose lengths fit in its " +
                     std::to_string(data_size) + " bytes, found lengths beyond them");
    }
  }
}

}  // namespace

void check_bag_structure(const std::filesystem::path& path) {
  const Checker check(path.string());
  FileBytes file(path);
  const std::string magic = "#ROSBAG V2.0\n";
  check_magic(path, file, magic);
  const BagLayout layout = read_file_header(check, file, magic.size());
  // The index section: connections, then chunk infos, back to back.
  ConnectionTypes types;
  const uint64_t infos_pos =
      read_connections(check, file, layout.index_pos, layout.connection_count, types);
  for (const ChunkInfo& info : read_chunk_infos(check, file, infos_pos, layout.chunk_count)) {
    const Record chunk = check.record(file, info.first);
    check.op(file, chunk, kOpChunk, "the chunk record that a chunk info points to");
    const IndexEntries entries = read_chunk_index(check, file, chunk, info, types);
    ChunkBytes inside(chunk_data(check, file, chunk), info.first);
    check_chunk_records(check, inside, entries, types);
  }
}

}  // namespace rave::io
