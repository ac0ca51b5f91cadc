#include "formats/mcap/mcap.hpp"

#include <algorithm>
#include <array>
#include <cstring>
#include <fstream>
#include <sstream>

namespace swath::mcap {
namespace {

constexpr std::string_view kMagic{"\x89MCAP0\r\n", 8};

enum Op : std::uint8_t {
  kHeader = 0x01, kFooter = 0x02, kSchema = 0x03, kChannel = 0x04, kMessage = 0x05,
  kChunk = 0x06, kMessageIndex = 0x07, kChunkIndex = 0x08, kStatistics = 0x0B,
  kSummaryOffset = 0x0E, kDataEnd = 0x0F
};

const std::array<std::uint32_t, 256>& crc_table() {
  static const std::array<std::uint32_t, 256> table = [] {
    std::array<std::uint32_t, 256> t{};
    for (std::uint32_t i = 0; i < 256; ++i) {
      std::uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c & 1u) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      t[i] = c;
    }
    return t;
  }();
  return table;
}

// Little-endian serialisation into a std::string buffer.
struct Out {
  std::string s;
  void u8(std::uint8_t v) { s.push_back(static_cast<char>(v)); }
  void u16(std::uint16_t v) { le(v, 2); }
  void u32(std::uint32_t v) { le(v, 4); }
  void u64(std::uint64_t v) { le(v, 8); }
  void str(std::string_view v) {
    u32(static_cast<std::uint32_t>(v.size()));
    s.append(v);
  }
  void le(std::uint64_t v, int n) {
    for (int i = 0; i < n; ++i) s.push_back(static_cast<char>((v >> (8 * i)) & 0xFF));
  }
};

std::string record(std::uint8_t op, std::string_view content) {
  Out o;
  o.u8(op);
  o.u64(content.size());
  o.s.append(content);
  return o.s;
}

// Bounds-checked little-endian reader over a byte range.
struct In {
  std::string_view b;
  std::size_t pos = 0;
  bool bad = false;
  bool need(std::size_t n) {
    if (bad || b.size() - pos < n) bad = true;
    return !bad;
  }
  std::uint64_t le(int n) {
    if (!need(static_cast<std::size_t>(n))) return 0;
    std::uint64_t v = 0;
    for (int i = 0; i < n; ++i) v |= std::uint64_t{static_cast<unsigned char>(b[pos + i])} << (8 * i);
    pos += static_cast<std::size_t>(n);
    return v;
  }
  std::uint8_t u8() { return static_cast<std::uint8_t>(le(1)); }
  std::uint16_t u16() { return static_cast<std::uint16_t>(le(2)); }
  std::uint32_t u32() { return static_cast<std::uint32_t>(le(4)); }
  std::uint64_t u64() { return le(8); }
  std::string_view bytes(std::uint64_t n) {
    if (n > b.size() || !need(static_cast<std::size_t>(n))) return {};
    std::string_view v = b.substr(pos, static_cast<std::size_t>(n));
    pos += static_cast<std::size_t>(n);
    return v;
  }
  std::string_view str() { return bytes(u32()); }
  std::string_view rest() {
    std::string_view v = b.substr(std::min(pos, b.size()));
    pos = b.size();
    return v;
  }
};

}  // namespace

std::uint32_t crc32(std::string_view bytes, std::uint32_t crc) {
  const auto& t = crc_table();
  crc = ~crc;
  for (char ch : bytes) crc = t[(crc ^ static_cast<unsigned char>(ch)) & 0xFFu] ^ (crc >> 8);
  return ~crc;
}

Writer::~Writer() { close(); }

bool Writer::open(const std::filesystem::path& path, WriterOptions options) {
  close();
  options_ = std::move(options);
  error_.clear();
  file_ = std::fopen(path.c_str(), "wb");
  if (file_ == nullptr) {
    error_ = path.string() + ": cannot open for writing: " + std::strerror(errno);
    return false;
  }
  offset_ = 0;
  data_crc_ = 0;
  emit(kMagic);
  Out h;
  h.str(options_.profile);
  h.str(options_.library);
  emit(record(kHeader, h.s));
  return ok();
}

void Writer::emit(std::string_view bytes) {
  if (file_ == nullptr || !ok()) return;
  if (std::fwrite(bytes.data(), 1, bytes.size(), file_) != bytes.size()) {
    error_ = std::string("write failed: ") + std::strerror(errno);
    return;
  }
  data_crc_ = crc32(bytes, data_crc_);
  offset_ += bytes.size();
}

std::uint16_t Writer::add_channel(std::string_view topic, std::string_view message_encoding,
                                  std::string_view schema_name, std::string_view schema_encoding,
                                  std::string_view schema_data) {
  const std::uint16_t schema_id = next_schema_id_++;
  Out s;
  s.u16(schema_id);
  s.str(schema_name);
  s.str(schema_encoding);
  s.str(schema_data);
  const std::string schema = record(kSchema, s.s);
  const std::uint16_t id = next_channel_id_++;
  Out c;
  c.u16(id);
  c.u16(schema_id);
  c.str(topic);
  c.str(message_encoding);
  c.u32(0);  // metadata: empty map
  const std::string channel = record(kChannel, c.s);
  // Schema and channel go into the chunk (before their first message) and the summary.
  chunk_ += schema;
  chunk_ += channel;
  schemas_ += schema;
  channels_ += channel;
  topics_.emplace(std::string(topic), id);
  return id;
}

std::uint16_t Writer::json_channel(std::string_view topic) {
  auto it = topics_.find(topic);
  if (it != topics_.end()) return it->second;
  std::string name(topic);
  std::replace(name.begin(), name.end(), '/', '.');
  if (!name.empty() && name.front() == '.') name.erase(0, 1);
  return add_channel(topic, "json", "swath." + name, "jsonschema", R"({"type":"object"})");
}

void Writer::write(std::uint16_t channel_id, std::uint64_t log_time_ns, std::string_view data) {
  if (file_ == nullptr) return;
  Out m;
  m.u16(channel_id);
  m.u32(sequence_[channel_id]++);
  m.u64(log_time_ns);
  m.u64(log_time_ns);
  m.s.append(data);
  if (chunk_index_.empty()) {
    chunk_start_ns_ = chunk_end_ns_ = log_time_ns;
  }
  chunk_start_ns_ = std::min(chunk_start_ns_, log_time_ns);
  chunk_end_ns_ = std::max(chunk_end_ns_, log_time_ns);
  chunk_index_[channel_id].emplace_back(log_time_ns, chunk_.size());
  chunk_ += record(kMessage, m.s);
  ++message_count_;
  ++channel_counts_[channel_id];
  start_ns_ = std::min(start_ns_, log_time_ns);
  end_ns_ = std::max(end_ns_, log_time_ns);
  if (chunk_.size() >= options_.chunk_size_bytes) flush_chunk();
}

void Writer::write_json(std::string_view topic, double t_s, std::string_view json) {
  const double ns = std::max(0.0, t_s) * 1e9;
  write(json_channel(topic), static_cast<std::uint64_t>(ns + 0.5), json);
}

void Writer::flush_chunk() {
  if (chunk_.empty()) return;
  Out c;
  c.u64(chunk_index_.empty() ? 0 : chunk_start_ns_);
  c.u64(chunk_index_.empty() ? 0 : chunk_end_ns_);
  c.u64(chunk_.size());
  c.u32(crc32(chunk_));
  c.str("");  // uncompressed
  c.u64(chunk_.size());
  c.s.append(chunk_);
  const std::string chunk = record(kChunk, c.s);
  ChunkIndex ci{};
  ci.start_ns = chunk_index_.empty() ? 0 : chunk_start_ns_;
  ci.end_ns = chunk_index_.empty() ? 0 : chunk_end_ns_;
  ci.offset = offset_;
  ci.length = chunk.size();
  ci.size = chunk_.size();
  emit(chunk);
  const std::uint64_t index_start = offset_;
  for (const auto& [channel, entries] : chunk_index_) {
    Out mi;
    mi.u16(channel);
    mi.u32(static_cast<std::uint32_t>(entries.size() * 16));
    for (const auto& [t, off] : entries) {
      mi.u64(t);
      mi.u64(off);
    }
    ci.index_offsets[channel] = offset_;
    emit(record(kMessageIndex, mi.s));
  }
  ci.index_length = offset_ - index_start;
  chunk_indexes_.push_back(std::move(ci));
  chunk_.clear();
  chunk_index_.clear();
}

bool Writer::close() {
  if (file_ == nullptr) return ok();
  flush_chunk();
  Out de;
  de.u32(data_crc_);
  emit(record(kDataEnd, de.s));

  // Summary: one group per record kind, each listed in the summary offsets.
  const std::uint64_t summary_start = offset_;
  std::uint32_t summary_crc = 0;
  std::string offsets;
  auto group = [&](std::uint8_t op, const std::string& bytes) {
    if (bytes.empty()) return;
    Out so;
    so.u8(op);
    so.u64(offset_);
    so.u64(bytes.size());
    offsets += record(kSummaryOffset, so.s);
    summary_crc = crc32(bytes, summary_crc);
    emit(bytes);
  };
  group(kSchema, schemas_);
  group(kChannel, channels_);
  std::string indexes;
  for (const ChunkIndex& ci : chunk_indexes_) {
    Out o;
    o.u64(ci.start_ns);
    o.u64(ci.end_ns);
    o.u64(ci.offset);
    o.u64(ci.length);
    o.u32(static_cast<std::uint32_t>(ci.index_offsets.size() * 10));
    for (const auto& [channel, off] : ci.index_offsets) {
      o.u16(channel);
      o.u64(off);
    }
    o.u64(ci.index_length);
    o.str("");
    o.u64(ci.size);
    o.u64(ci.size);
    indexes += record(kChunkIndex, o.s);
  }
  group(kChunkIndex, indexes);
  Out st;
  st.u64(message_count_);
  st.u16(static_cast<std::uint16_t>(next_schema_id_ - 1));
  st.u32(static_cast<std::uint32_t>(next_channel_id_ - 1));
  st.u32(0);  // attachments
  st.u32(0);  // metadata
  st.u32(static_cast<std::uint32_t>(chunk_indexes_.size()));
  st.u64(message_count_ == 0 ? 0 : start_ns_);
  st.u64(end_ns_);
  st.u32(static_cast<std::uint32_t>(channel_counts_.size() * 10));
  for (const auto& [channel, n] : channel_counts_) {
    st.u16(channel);
    st.u64(n);
  }
  group(kStatistics, record(kStatistics, st.s));
  const std::uint64_t summary_offset_start = offset_;
  summary_crc = crc32(offsets, summary_crc);
  emit(offsets);
  Out f;
  f.u8(kFooter);
  f.u64(20);
  f.u64(summary_start);
  f.u64(summary_offset_start);
  summary_crc = crc32(f.s, summary_crc);
  f.u32(summary_crc);
  emit(f.s);
  emit(kMagic);
  if (std::fclose(file_) != 0 && ok()) error_ = std::string("close failed: ") + std::strerror(errno);
  file_ = nullptr;
  return ok();
}

namespace {

struct Parser {
  File file;
  const std::vector<std::string>& topics;
  std::string error;

  bool wanted(std::uint16_t channel) const {
    if (topics.empty()) return true;
    auto it = file.channels.find(channel);
    return it != file.channels.end() &&
           std::find(topics.begin(), topics.end(), it->second.topic) != topics.end();
  }

  // Parses a sequence of records (the data section or a chunk's content).
  bool records(std::string_view bytes, std::uint64_t base, bool in_chunk, bool& data_end) {
    In in{bytes};
    while (in.pos < bytes.size()) {
      const std::uint64_t at = base + in.pos;
      const std::uint8_t op = in.u8();
      const std::uint64_t len = in.u64();
      std::string_view body = in.bytes(len);
      if (in.bad) {
        error = "record at byte " + std::to_string(at) + " (opcode " + std::to_string(op) +
                ") runs past the end";
        return false;
      }
      In r{body};
      switch (op) {
        case kHeader:
          file.profile = r.str();
          file.library = r.str();
          break;
        case kChannel: {
          Channel c;
          c.id = r.u16();
          c.schema_id = r.u16();
          c.topic = r.str();
          c.message_encoding = r.str();
          if (r.bad) return fail(at, "truncated channel");
          file.channels[c.id] = c;
          break;
        }
        case kMessage: {
          Message m;
          m.channel_id = r.u16();
          m.sequence = r.u32();
          m.log_time_ns = r.u64();
          r.u64();  // publish time
          if (r.bad) return fail(at, "truncated message");
          if (!file.channels.count(m.channel_id)) return fail(at, "message on unknown channel");
          if (wanted(m.channel_id)) {
            m.topic = file.channels[m.channel_id].topic;
            m.data = std::string(r.rest());
            file.messages.push_back(std::move(m));
          }
          break;
        }
        case kChunk: {
          if (in_chunk) return fail(at, "chunk inside a chunk");
          r.u64();
          r.u64();
          const std::uint64_t size = r.u64();
          const std::uint32_t crc = r.u32();
          const std::string_view compression = r.str();
          const std::uint64_t n = r.u64();
          std::string_view content = r.bytes(n);
          if (r.bad) return fail(at, "truncated chunk");
          if (!compression.empty()) return fail(at, "unsupported chunk compression '" +
                                                        std::string(compression) + "'");
          if (size != n) return fail(at, "chunk size mismatch");
          if (crc != 0 && crc32(content) != crc) return fail(at, "chunk CRC mismatch");
          ++file.chunks;
          bool inner_end = false;
          if (!records(content, 0, true, inner_end)) return false;
          break;
        }
        case kDataEnd:
          if (in_chunk) return fail(at, "data end inside a chunk");
          data_end = true;
          data_end_at = at;
          data_end_crc = r.u32();
          return true;
        case kFooter:
          return fail(at, "footer before data end");
        default:
          break;  // schemas, indexes, attachments, metadata: not needed to read messages
      }
    }
    return true;
  }
  bool fail(std::uint64_t at, const std::string& what) {
    error = "record at byte " + std::to_string(at) + ": " + what;
    return false;
  }
  std::uint64_t data_end_at = 0;
  std::uint32_t data_end_crc = 0;
};

}  // namespace

Result<File> parse(std::string_view bytes, const std::vector<std::string>& topics) {
  if (bytes.size() < 2 * kMagic.size() + 29 || bytes.substr(0, 8) != kMagic)
    return make_error("not an MCAP file (bad magic or too short)");
  if (bytes.substr(bytes.size() - 8) != kMagic)
    return make_error("MCAP file is truncated (no trailing magic)");
  Parser p{File{}, topics, {}};
  bool data_end = false;
  const std::string_view body = bytes.substr(8, bytes.size() - 8);
  // Parse the data section; it stops at the Data End record.
  if (!p.records(body, 8, false, data_end)) return make_error(p.error);
  if (!data_end) return make_error("MCAP file has no data end record");
  if (p.data_end_crc != 0 &&
      crc32(bytes.substr(0, static_cast<std::size_t>(p.data_end_at))) != p.data_end_crc)
    return make_error("MCAP data section CRC mismatch");
  // Footer: the last 8 + 29 bytes before the trailing magic.
  In f{bytes.substr(bytes.size() - 8 - 29, 29)};
  const std::uint8_t op = f.u8();
  const std::uint64_t len = f.u64();
  const std::uint64_t summary_start = f.u64();
  f.u64();
  const std::uint32_t summary_crc = f.u32();
  if (op != kFooter || len != 20) return make_error("MCAP footer record is missing");
  if (summary_start != 0) {
    p.file.has_summary = true;
    const std::size_t footer_at = bytes.size() - 8 - 29;
    if (summary_start > footer_at) return make_error("MCAP summary start is out of range");
    if (summary_crc != 0 &&
        crc32(bytes.substr(static_cast<std::size_t>(summary_start),
                           footer_at + 25 - static_cast<std::size_t>(summary_start))) != summary_crc)
      return make_error("MCAP summary CRC mismatch");
  }
  return std::move(p.file);
}

Result<File> read_file(const std::filesystem::path& path, const std::vector<std::string>& topics) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return make_error(path.string() + ": cannot open");
  std::ostringstream ss;
  ss << in.rdbuf();
  auto r = parse(ss.str(), topics);
  if (!r) return make_error(path.string() + ": " + r.error());
  return r;
}

}  // namespace swath::mcap
