// MCAP (https://mcap.dev/spec) writer and reader of our own, standard library only, so both
// the robot (swath-exec) and the simulator can log a mission that Foxglove and the MCAP tools
// open. The writer streams: messages go into uncompressed chunks (each with its CRC-32 and
// message indexes); close() appends the summary (schemas, channels, chunk indexes, statistics,
// summary offsets) so indexed readers can seek. The reader checks every CRC it finds.
// No exceptions: failures are reported through ok()/error() and Result.
#pragma once

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "formats/geo/result.hpp"

namespace swath::mcap {

std::uint32_t crc32(std::string_view bytes, std::uint32_t crc = 0);  // zlib / IEEE 802.3

struct WriterOptions {
  std::string profile;                       // "" = no profile (plain JSON messages)
  std::string library = "swath-mcap";
  std::size_t chunk_size_bytes = 1 << 20;    // a chunk is closed once it grows past this
};

class Writer {
 public:
  Writer() = default;
  ~Writer();
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;

  bool open(const std::filesystem::path& path, WriterOptions options = {});
  // A JSON channel for `topic`, created on first use with a permissive JSON schema.
  std::uint16_t json_channel(std::string_view topic);
  std::uint16_t add_channel(std::string_view topic, std::string_view message_encoding,
                            std::string_view schema_name, std::string_view schema_encoding,
                            std::string_view schema_data);
  void write(std::uint16_t channel_id, std::uint64_t log_time_ns, std::string_view data);
  // Convenience for JSON logs: topic + seconds.
  void write_json(std::string_view topic, double t_s, std::string_view json);
  bool close();  // writes the summary; safe to call twice
  bool ok() const { return error_.empty(); }
  const std::string& error() const { return error_; }
  std::uint64_t message_count() const { return message_count_; }

 private:
  struct ChunkIndex {
    std::uint64_t start_ns, end_ns, offset, length, index_length, size;
    std::map<std::uint16_t, std::uint64_t> index_offsets;
  };
  void emit(std::string_view bytes);
  void flush_chunk();

  std::FILE* file_ = nullptr;
  std::string error_;
  WriterOptions options_;
  std::uint64_t offset_ = 0;
  std::uint32_t data_crc_ = 0;
  std::string schemas_;   // serialized schema records, repeated in the summary
  std::string channels_;  // serialized channel records, repeated in the summary
  std::map<std::string, std::uint16_t, std::less<>> topics_;
  std::uint16_t next_schema_id_ = 1;
  std::uint16_t next_channel_id_ = 1;
  std::string chunk_;     // records of the open chunk
  std::uint64_t chunk_start_ns_ = 0, chunk_end_ns_ = 0;
  std::map<std::uint16_t, std::vector<std::pair<std::uint64_t, std::uint64_t>>> chunk_index_;
  std::vector<ChunkIndex> chunk_indexes_;
  std::map<std::uint16_t, std::uint64_t> channel_counts_;
  std::map<std::uint16_t, std::uint32_t> sequence_;
  std::uint64_t message_count_ = 0, start_ns_ = UINT64_MAX, end_ns_ = 0;
};

struct Channel {
  std::uint16_t id = 0;
  std::string topic;
  std::string message_encoding;
  std::uint16_t schema_id = 0;
};

struct Message {
  std::uint16_t channel_id = 0;
  std::string topic;
  std::uint32_t sequence = 0;
  std::uint64_t log_time_ns = 0;
  std::string data;
  double t_s() const { return static_cast<double>(log_time_ns) * 1e-9; }
};

struct File {
  std::string profile;
  std::string library;
  std::map<std::uint16_t, Channel> channels;
  std::vector<Message> messages;  // in file order
  std::size_t chunks = 0;
  bool has_summary = false;
};

// Reads a whole file (data section, chunks included) and validates magic, record framing,
// chunk CRCs, the data-section CRC and the summary CRC. Only messages on `topics` are kept
// (empty = all).
Result<File> read_file(const std::filesystem::path& path,
                       const std::vector<std::string>& topics = {});
Result<File> parse(std::string_view bytes, const std::vector<std::string>& topics = {});

}  // namespace swath::mcap
