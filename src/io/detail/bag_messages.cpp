#include "io/detail/bag_messages.h"

#include <ros/header.h>
#include <ros/serialization.h>
#include <rosbag/bag.h>
#include <rosbag/chunked_file.h>
#include <rosbag/constants.h>
#include <rosbag/exceptions.h>
#include <rosbag/query.h>
#include <rosbag/view.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <set>

#include "io/error.h"

namespace breathcam::detail {

namespace {

const std::string kVersion200 = "#ROSBAG V2.0\n";

// A record's header fields, the position and length of its data. Records are
// <uint32 header length><header: name=value fields><uint32 data length><data>,
// little-endian (bag format 2.0).
struct Record {
  ros::M_string fields;
  uint64_t data_pos = 0;
  uint32_t data_len = 0;
};

uint32_t le32(const uint8_t* p) {
  uint32_t v;
  std::memcpy(&v, p, 4);  // the bag is little-endian, as is every host we build for
  return v;
}

// The record's header from `bytes`: name=value fields, each after its
// little-endian uint32 length; false when malformed. (Not roscpp's
// ros::Header::parse: it reads past the buffer when a field's length does,
// found by fuzz_bag.)
bool parse_fields(const uint8_t* bytes, uint32_t n, ros::M_string& fields) {
  fields.clear();
  uint64_t at = 0;
  while (at < n) {
    if (at + 4 > n) return false;
    const uint32_t len = le32(bytes + at);
    at += 4;
    if (len > n - at) return false;
    const char* f = reinterpret_cast<const char*>(bytes + at);
    const char* eq = static_cast<const char*>(std::memchr(f, '=', len));
    if (!eq) return false;
    fields[std::string(f, eq)] = std::string(eq + 1, f + len);
    at += len;
  }
  return true;
}

std::optional<std::string> field(const ros::M_string& f, const std::string& name) {
  const auto it = f.find(name);
  if (it == f.end()) return std::nullopt;
  return it->second;
}

std::optional<uint32_t> field32(const ros::M_string& f, const std::string& name) {
  const auto v = field(f, name);
  if (!v || v->size() != 4) return std::nullopt;
  return le32(reinterpret_cast<const uint8_t*>(v->data()));
}

// The record at `off` of an in-memory chunk; false when it does not fit.
bool record_in(std::vector<uint8_t>& chunk, uint64_t& off, Record& r) {
  const uint64_t n = chunk.size();
  if (off + 4 > n) return false;
  const uint32_t hlen = le32(&chunk[off]);
  if (off + 8 + hlen > n || !parse_fields(&chunk[off + 4], hlen, r.fields)) return false;
  r.data_len = le32(&chunk[off + 4 + hlen]);
  r.data_pos = off + 8 + hlen;
  if (r.data_pos + r.data_len > n) return false;
  off = r.data_pos + r.data_len;
  return true;
}

struct SalvagedChunk {
  uint64_t data_pos = 0;
  uint32_t stored_len = 0, size = 0;
  rosbag::CompressionType compression = rosbag::compression::Uncompressed;
};

struct SalvagedMessage {
  uint32_t conn = 0;
  int64_t record_ns = 0;
  size_t chunk = 0;
  uint64_t offset = 0;
  uint32_t length = 0;
};

// A chunk's uncompressed size is allocated before it is decompressed: an
// uncompressed chunk is its stored length, a compressed one at most 1 GiB
// (RealSense writes chunks of about 1 MB).
bool chunk_size_plausible(const std::string& compression, uint32_t size, uint32_t stored) {
  if (compression == rosbag::COMPRESSION_NONE) return size == stored;
  return size <= (1u << 30);
}

// A top-level record of the file, at byte `pos`, with its op code (0: none).
struct TopRecord {
  uint64_t pos = 0;
  Record record;
  char op = 0;
};

// The data of a top-level record, read from `in`; false when the file ends first.
bool read_data(std::ifstream& in, const TopRecord& t, std::vector<uint8_t>& out) {
  out.resize(t.record.data_len);
  return in.seekg(static_cast<std::streamoff>(t.record.data_pos)) &&
         (out.empty() || in.read(reinterpret_cast<char*>(out.data()), out.size()));
}

// Walks the file's top-level records from after its version line: each one
// that fits the file and whose header parses goes to `visit` (with the open
// file), which returns "" to go on or why to stop. Returns why the walk
// stopped: "" at the file's end, else the first record that does not fit or
// parse, or visit's reason. Both the check before librosbag and the salvage
// of a damaged file read the records this way.
template <class Visit>
std::string walk_records(const std::string& path, Visit&& visit) {
  std::ifstream in(path, std::ios::binary);
  const uint64_t size = std::filesystem::file_size(path);
  std::vector<uint8_t> head;
  for (uint64_t pos = kVersion200.size(); pos < size;) {
    const std::string at = " at byte " + std::to_string(pos);
    uint8_t b[4];
    if (pos + 4 > size || !in.seekg(static_cast<std::streamoff>(pos)) ||
        !in.read(reinterpret_cast<char*>(b), 4))
      return "a record is cut short" + at;
    const uint32_t hlen = le32(b);
    if (pos + 8 + static_cast<uint64_t>(hlen) > size)
      return "the record" + at + " runs past the end of the file";
    head.resize(static_cast<size_t>(hlen) + 4);
    if (!in.read(reinterpret_cast<char*>(head.data()), hlen + 4))
      return "a record is cut short" + at;
    TopRecord t;
    t.pos = pos;
    t.record.data_len = le32(&head[hlen]);
    t.record.data_pos = pos + 8 + hlen;
    if (t.record.data_pos + t.record.data_len > size)
      return "the record" + at + " runs past the end of the file";
    if (!parse_fields(head.data(), hlen, t.record.fields))
      return "the record" + at + " has a corrupt header";
    const std::string op = field(t.record.fields, rosbag::OP_FIELD_NAME).value_or("");
    t.op = op.size() == 1 ? op[0] : 0;
    if (std::string why = visit(t, in); !why.empty()) return why;
    pos = t.record.data_pos + t.record.data_len;
  }
  return "";
}

// Why the file's top-level records do not fit it (a length past its end, an
// index_pos that is not a record's start, data librosbag would misread), or
// "" when they do.
std::string records_misfit(const std::string& path) {
  uint64_t index_pos = 0;
  std::set<uint64_t> starts;
  std::vector<uint8_t> data;
  const std::string why = walk_records(path, [&](const TopRecord& t, std::ifstream& in) {
    const std::string at = " at byte " + std::to_string(t.pos);
    if (starts.empty()) {
      const auto v = field(t.record.fields, rosbag::INDEX_POS_FIELD_NAME);
      if (!v || v->size() != 8) return std::string("the file header has no index position");
      std::memcpy(&index_pos, v->data(), 8);
    }
    starts.insert(t.pos);
    if (t.op == static_cast<char>(rosbag::OP_CONNECTION)) {
      // Its data is a header too, which librosbag parses with roscpp's
      // unchecked parser (found by fuzz_bag).
      ros::M_string inner;
      if (!read_data(in, t, data)) return "a record is cut short" + at;
      if (!parse_fields(data.data(), t.record.data_len, inner))
        return "the connection record" + at + " is corrupt";
    }
    if (t.op == static_cast<char>(rosbag::OP_CHUNK)) {
      const auto chunk_size = field32(t.record.fields, rosbag::SIZE_FIELD_NAME);
      if (!chunk_size ||
          !chunk_size_plausible(field(t.record.fields, rosbag::COMPRESSION_FIELD_NAME).value_or(""),
                                *chunk_size, t.record.data_len))
        return "the chunk" + at + " claims an implausible size";
    }
    return std::string();
  });
  if (!why.empty()) return why;
  if (index_pos == 0) return "the file has no index (never closed)";
  if (!starts.count(index_pos))
    return "its index position (byte " + std::to_string(index_pos) + ") is not a record's start";
  return "";
}

}  // namespace

class BagMessages::Impl {
 public:
  std::string path;
  std::vector<BagTopic> topics;
  std::optional<BagSalvage> salvage;
  std::vector<uint8_t> buffer;
  // Read by rosbag.
  std::unique_ptr<rosbag::Bag> bag;
  std::vector<rosbag::MessageInstance> instances;
  // Salvaged.
  rosbag::ChunkedFile file;
  std::map<uint32_t, BagTopic> connections;
  std::vector<SalvagedChunk> chunks;
  std::vector<SalvagedMessage> salvaged;
  size_t loaded_chunk = std::numeric_limits<size_t>::max();
  std::vector<uint8_t> chunk_bytes, stored_bytes;

  void open_with_rosbag() {
    bag = std::make_unique<rosbag::Bag>();
    bag->open(path, rosbag::bagmode::Read);
    rosbag::View all(*bag);
    for (const rosbag::ConnectionInfo* c : all.getConnections())
      add_topic({c->topic, c->datatype, c->md5sum});
  }

  void add_topic(const BagTopic& t) {
    for (const BagTopic& have : topics)
      if (have.name == t.name) return;
    topics.push_back(t);
  }

  // Reads `n` bytes at `pos` of the file into `out`.
  void read_at(uint64_t pos, uint32_t n, std::vector<uint8_t>& out) {
    out.resize(n);
    file.seek(pos);
    if (n > 0) file.read(out.data(), n);
  }

  void load_chunk(size_t i) {
    if (loaded_chunk == i) return;
    loaded_chunk = std::numeric_limits<size_t>::max();
    const SalvagedChunk& c = chunks[i];
    read_at(c.data_pos, c.stored_len, stored_bytes);
    if (c.compression == rosbag::compression::Uncompressed) {
      chunk_bytes = stored_bytes;
    } else {
      chunk_bytes.resize(c.size);
      file.decompress(c.compression, chunk_bytes.data(), c.size, stored_bytes.data(), c.stored_len);
    }
    loaded_chunk = i;
  }

  // Walks the file's records from the start, keeping the messages of every
  // chunk that is whole and decodes, up to the first that is not.
  void salvage_walk(const std::string& rosbag_error) {
    BagSalvage s;
    s.rosbag_error = rosbag_error;
    s.file_bytes = std::filesystem::file_size(path);
    s.read_bytes = kVersion200.size();
    file.openRead(path);
    std::vector<uint8_t> data;
    s.stop = walk_records(path, [&](const TopRecord& t, std::ifstream& in) {
      const std::string at = " at byte " + std::to_string(t.pos);
      if (t.op == static_cast<char>(rosbag::OP_FILE_HEADER) &&
          !field(t.record.fields, rosbag::ENCRYPTOR_FIELD_NAME).value_or("").empty())
        return std::string("it is encrypted");
      if (t.op == static_cast<char>(rosbag::OP_CONNECTION)) {
        if (!read_data(in, t, data)) return "a record is cut short" + at;
        add_connection(t.record.fields, data);
      }
      if (t.op == static_cast<char>(rosbag::OP_CHUNK)) {
        if (!add_chunk(t.record)) return "the chunk" + at + " is corrupt";
        s.read_bytes = t.record.data_pos + t.record.data_len;
        ++s.chunks;
      }
      return std::string();
    });
    if (s.stop.empty()) s.stop = "the file ends, with no index";
    std::stable_sort(salvaged.begin(), salvaged.end(),
                     [](const auto& a, const auto& b) { return a.record_ns < b.record_ns; });
    for (const auto& [id, t] : connections) add_topic(t);
    salvage = s;
  }

  void add_connection(const ros::M_string& fields, std::vector<uint8_t>& data) {
    const auto conn = field32(fields, rosbag::CONNECTION_FIELD_NAME);
    const auto topic = field(fields, rosbag::TOPIC_FIELD_NAME);
    ros::M_string header;
    if (!conn || !topic || !parse_fields(data.data(), data.size(), header)) return;
    connections[*conn] = {*topic, field(header, "type").value_or(""),
                          field(header, "md5sum").value_or("")};
  }

  // Decodes a chunk and keeps its connections and messages; false (and
  // nothing kept) when it does not decode or its records do not fit.
  bool add_chunk(const Record& r) {
    SalvagedChunk c;
    c.data_pos = r.data_pos;
    c.stored_len = r.data_len;
    const std::string comp = field(r.fields, rosbag::COMPRESSION_FIELD_NAME).value_or("");
    const auto size = field32(r.fields, rosbag::SIZE_FIELD_NAME);
    if (!size || !chunk_size_plausible(comp, *size, r.data_len)) return false;
    c.size = *size;
    if (comp == rosbag::COMPRESSION_LZ4)
      c.compression = rosbag::compression::LZ4;
    else if (comp == rosbag::COMPRESSION_BZ2)
      c.compression = rosbag::compression::BZ2;
    else if (comp != rosbag::COMPRESSION_NONE)
      return false;
    chunks.push_back(c);
    try {
      load_chunk(chunks.size() - 1);
    } catch (const std::exception&) {
      chunks.pop_back();
      return false;
    }
    std::vector<SalvagedMessage> found;
    std::vector<std::pair<ros::M_string, std::vector<uint8_t>>> conns;
    for (uint64_t off = 0; off < chunk_bytes.size();) {
      Record in;
      if (!record_in(chunk_bytes, off, in)) {
        chunks.pop_back();
        loaded_chunk = std::numeric_limits<size_t>::max();
        return false;
      }
      const std::string op = field(in.fields, rosbag::OP_FIELD_NAME).value_or("");
      if (op.size() != 1) continue;
      if (op[0] == static_cast<char>(rosbag::OP_CONNECTION)) {
        conns.emplace_back(in.fields,
                           std::vector<uint8_t>(chunk_bytes.begin() + in.data_pos,
                                                chunk_bytes.begin() + in.data_pos + in.data_len));
      } else if (op[0] == static_cast<char>(rosbag::OP_MSG_DATA)) {
        const auto conn = field32(in.fields, rosbag::CONNECTION_FIELD_NAME);
        const auto time = field(in.fields, rosbag::TIME_FIELD_NAME);
        if (!conn || !time || time->size() != 8) continue;
        const auto* t = reinterpret_cast<const uint8_t*>(time->data());
        const int64_t ns = int64_t{le32(t)} * 1000000000 + le32(t + 4);
        found.push_back({*conn, ns, chunks.size() - 1, in.data_pos, in.data_len});
      }
    }
    for (auto& [f, data] : conns) add_connection(f, data);
    salvaged.insert(salvaged.end(), found.begin(), found.end());
    return true;
  }
};

BagMessages::BagMessages(const std::string& path) : impl_(std::make_unique<Impl>()) {
  impl_->path = path;
  std::string start;
  {
    std::ifstream in(path, std::ios::binary);
    if (!in) fail(path, std::string("cannot open: ") + std::strerror(errno));
    start.resize(kVersion200.size());
    in.read(start.data(), static_cast<std::streamsize>(start.size()));
    start.resize(static_cast<size_t>(in.gcount()));
  }
  if (start.rfind("#ROSBAG V", 0) != 0)
    fail(path, "not a ROS bag (it does not start with \"#ROSBAG V\")");
  // Only format 2.0 (what every RealSense tool writes), and only a file whose
  // first line is exactly its version line: librosbag takes whatever its
  // sscanf reads as 2.0 ("#ROSBAG V2.0\0…" up to the first newline, found by
  // fuzz_bag) and would parse records the walk below never saw.
  if (start != kVersion200)
    fail(path,
         "not a ROS bag of format 2.0 (its first line is not \"#ROSBAG V2.0\"); "
         "breathcam reads the bags RealSense tools write, format 2.0");
  // librosbag trusts the lengths it reads (a corrupt one made it allocate
  // 1.8 GB for a 14 KB file, found by fuzz_bag); it is given only files whose
  // records all fit and whose index starts on one of them.
  const std::string misfit = records_misfit(path);
  if (!misfit.empty()) {
    try {
      impl_->salvage_walk(misfit);
    } catch (const std::exception& e2) {
      fail(path, "its records cannot be read (" + misfit + "): " + e2.what());
    }
    return;
  }
  try {
    impl_->open_with_rosbag();
    return;
  } catch (const std::exception& e) {
    impl_->bag.reset();
    try {
      impl_->salvage_walk(e.what());
    } catch (const std::exception& e2) {
      fail(path, std::string("rosbag cannot open it (") + e.what() +
                     ") and its records cannot be read: " + e2.what());
    }
  }
}

BagMessages::~BagMessages() = default;

const std::vector<BagTopic>& BagMessages::topics() const {
  return impl_->topics;
}

const std::optional<BagSalvage>& BagMessages::salvage() const {
  return impl_->salvage;
}

std::vector<BagMessage> BagMessages::messages(const std::string& topic) {
  std::vector<BagMessage> out;
  Impl& m = *impl_;
  if (m.bag) {
    rosbag::View view(*m.bag, rosbag::TopicQuery(topic));
    for (const rosbag::MessageInstance& mi : view) {
      out.push_back({static_cast<int64_t>(mi.getTime().toNSec()), m.instances.size()});
      m.instances.push_back(mi);
    }
    return out;
  }
  for (size_t i = 0; i < m.salvaged.size(); ++i) {
    const auto c = m.connections.find(m.salvaged[i].conn);
    if (c != m.connections.end() && c->second.name == topic)
      out.push_back({m.salvaged[i].record_ns, i});
  }
  return out;
}

const std::vector<uint8_t>& BagMessages::read(const BagMessage& message) {
  Impl& m = *impl_;
  try {
    if (m.bag) {
      const rosbag::MessageInstance& mi = m.instances.at(message.id);
      m.buffer.resize(mi.size());
      ros::serialization::OStream out(m.buffer.data(), static_cast<uint32_t>(m.buffer.size()));
      mi.write(out);
    } else {
      const SalvagedMessage& s = m.salvaged.at(message.id);
      m.load_chunk(s.chunk);
      m.buffer.assign(m.chunk_bytes.begin() + s.offset,
                      m.chunk_bytes.begin() + s.offset + s.length);
    }
  } catch (const std::exception& e) {
    fail(m.path, "cannot read the message recorded at " + std::to_string(message.record_ns) +
                     " ns: " + e.what());
  }
  return m.buffer;
}

}  // namespace breathcam::detail
