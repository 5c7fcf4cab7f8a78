#include "io/mkv_recording.h"

extern "C" {
#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
#include <libavutil/dict.h>
#include <libavutil/error.h>
#include <libavutil/log.h>
}

#include <cmath>
#include <cstring>
#include <deque>
#include <filesystem>
#include <fstream>

#include "io/error.h"
#include "io/k4a_calibration.h"

namespace breathcam {

namespace {

std::string av_error(int code) {
  char buf[AV_ERROR_MAX_STRING_SIZE] = {};
  av_strerror(code, buf, sizeof buf);
  return buf;
}

std::string tag(const AVDictionary* d, const char* key) {
  const AVDictionaryEntry* e = av_dict_get(d, key, nullptr, 0);
  return e ? e->value : "";
}

std::string fmt_s(double t) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3f s", t);
  return buf;
}

struct CloseInput {
  void operator()(AVFormatContext* c) const { avformat_close_input(&c); }
};
struct FreePacket {
  void operator()(AVPacket* p) const { av_packet_free(&p); }
};

// Whether the file holds its whole Matroska segment: the EBML header, then
// the Segment element, whose size the recorder writes when it closes the
// file (a recorder that crashed leaves it unknown, all ones). Returns "" or
// why the file looks cut short.
std::string cut_short_reason(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  unsigned char b[64] = {};
  f.read(reinterpret_cast<char*>(b), sizeof b);
  const size_t got = static_cast<size_t>(f.gcount());
  size_t at = 0;
  // An EBML variable-length integer: its length is the leading zero bits + 1.
  auto vint = [&](bool keep_marker, bool& unknown) -> uint64_t {
    if (at >= got || b[at] == 0) throw std::runtime_error("bad vint");
    int len = 1;
    while (!(b[at] & (0x80 >> (len - 1)))) ++len;
    if (at + len > got) throw std::runtime_error("short");
    uint64_t v = keep_marker ? b[at] : b[at] & (0xff >> len);
    bool ones = (b[at] & (0xff >> len)) == (0xff >> len);
    for (int i = 1; i < len; ++i) v = v << 8 | b[at + i], ones = ones && b[at + i] == 0xff;
    at += len;
    unknown = ones;
    return v;
  };
  try {
    bool unknown = false;
    if (vint(true, unknown) != 0x1A45DFA3) return "";
    at += vint(false, unknown);  // past the EBML header
    if (vint(true, unknown) != 0x18538067) return "";
    const uint64_t size = vint(false, unknown);
    if (unknown) return "its segment's size was never written (the recorder did not finish)";
    const uint64_t end = at + size, file = std::filesystem::file_size(path);
    if (end > file)
      return "it ends at byte " + std::to_string(file) + " where its segment says " +
             std::to_string(end);
  } catch (const std::exception&) {
  }
  return "";
}

class MkvSource : public FrameSource {
 public:
  MkvSource(const std::string& path, const RecordingOptions& o) : path_(path), options_(o) {
    // FFmpeg's own messages stay quiet (the K4A tracks it does not know, a
    // file cut short): what matters reaches the user as an Error or a warning.
    av_log_set_level(AV_LOG_FATAL);
    AVFormatContext* ctx = nullptr;
    // Matroska only, without probing every format FFmpeg knows.
    const int r =
        avformat_open_input(&ctx, path.c_str(), av_find_input_format("matroska"), nullptr);
    if (r < 0) fail(path, "cannot be read as a Matroska recording: " + av_error(r));
    ctx_.reset(ctx);
    std::string calibration, names;
    for (unsigned i = 0; i < ctx_->nb_streams; ++i) {
      const AVStream* st = ctx_->streams[i];
      const AVCodecParameters* p = st->codecpar;
      const std::string title = tag(st->metadata, "title");
      if (p->codec_type == AVMEDIA_TYPE_ATTACHMENT) {
        if (tag(st->metadata, "filename") == "calibration.json" && p->extradata)
          calibration.assign(reinterpret_cast<const char*>(p->extradata), p->extradata_size);
        continue;
      }
      names += (names.empty() ? "" : ", ") + (title.empty() ? "untitled" : title);
      if (title == "DEPTH") depth_ = static_cast<int>(i);
      if (title == "IR") ir_ = static_cast<int>(i);
    }
    if (depth_ < 0)
      fail(path, "has no DEPTH track (its tracks: " + (names.empty() ? "none" : names) +
                     "); a colour-only recording has no depth to measure");
    check_b16g(depth_, "DEPTH");
    if (ir_ >= 0) {
      try {
        check_b16g(ir_, "IR");
      } catch (const Error& e) {
        warnings_.push_back(std::string(e.what()) + ": the IR track is left out");
        ir_ = -1;
      }
    }
    if (!options_.load_ir) ir_ = -1;
    if (calibration.empty())
      fail(path,
           "has no calibration.json attachment (k4arecorder embeds the device's factory "
           "calibration; without it the depth camera's intrinsics are unknown)");
    const AVStream* ds = ctx_->streams[depth_];
    const std::string mode = tag(ds->metadata, "K4A_DEPTH_MODE");
    if (mode.empty()) fail(path, "its DEPTH track has no K4A_DEPTH_MODE tag");
    CameraInfo cam;
    cam.name = options_.camera_name.empty() ? recording_stem(path) : options_.camera_name;
    cam.intrinsics = k4a_depth_intrinsics(calibration, mode, path + " (calibration.json)");
    if (cam.intrinsics.width != ds->codecpar->width ||
        cam.intrinsics.height != ds->codecpar->height)
      fail(path, "its DEPTH track is " + std::to_string(ds->codecpar->width) + "×" +
                     std::to_string(ds->codecpar->height) + " but depth mode " + mode + " is " +
                     std::to_string(cam.intrinsics.width) + "×" +
                     std::to_string(cam.intrinsics.height));
    cameras_.push_back(cam);
    const std::string offset = tag(ctx_->metadata, "K4A_START_OFFSET_NS");
    if (!offset.empty()) {
      char* end = nullptr;
      const long long ns = std::strtoll(offset.c_str(), &end, 10);
      if (end == offset.c_str() || *end != '\0')
        fail(path, "its K4A_START_OFFSET_NS tag \"" + offset + "\" is not a number");
      start_offset_s_ = ns * 1e-9;
    }
    if (ds->nb_frames > 0) size_hint_ = ds->nb_frames;
    cut_reason_ = cut_short_reason(path);
    packet_.reset(av_packet_alloc());
    if (!packet_) fail(path, "out of memory");
  }

  const std::vector<CameraInfo>& cameras() const override { return cameras_; }
  int64_t size_hint() const override { return size_hint_; }
  const std::vector<std::string>& warnings() const override { return warnings_; }

  std::optional<Frame> next() override {
    for (;;) {
      // A depth frame goes out once its IR has come, or cannot come any more.
      if (!pending_.empty() && (ir_ < 0 || pending_.front().ir || pending_.size() > 1 || ended_)) {
        return pop_pending();
      }
      if (ended_) return std::nullopt;
      read_packet();
    }
  }

 private:
  // (Out of line and by swap: GCC 12 warns falsely of uninitialised
  // members when an optional<Frame> is move-constructed inline here.)
  std::optional<Frame> pop_pending() {
    std::optional<Frame> f(std::in_place);
    std::swap(*f, pending_.front());
    pending_.pop_front();
    f->index = emitted_++;
    return f;
  }

  void check_b16g(int stream, const char* what) {
    const AVCodecParameters* p = ctx_->streams[stream]->codecpar;
    const uint32_t b16g = MKTAG('b', '1', '6', 'g');
    if (p->codec_id != AV_CODEC_ID_RAWVIDEO || p->codec_tag != b16g)
      fail(path_, std::string("its ") + what + " track is " + avcodec_get_name(p->codec_id) +
                      ", not 16-bit raw depth (b16g)");
    if (p->width <= 0 || p->height <= 0)
      fail(path_, std::string("its ") + what + " track has no image size");
  }

  // Reads one packet; a depth packet becomes a pending frame, an IR packet
  // joins the pending frame of its time.
  void read_packet() {
    const int r = av_read_frame(ctx_.get(), packet_.get());
    if (r < 0) {
      if (r != AVERROR_EOF)
        cut_short("reading stopped (" + av_error(r) + ")");
      else if (ctx_->pb && ctx_->pb->error < 0)
        cut_short("reading stopped (" + av_error(ctx_->pb->error) + ")");
      else if (!cut_reason_.empty())
        cut_short(cut_reason_);
      ended_ = true;
      return;
    }
    struct Unref {
      AVPacket* p;
      ~Unref() { av_packet_unref(p); }
    } unref{packet_.get()};
    const int s = packet_->stream_index;
    if (s != depth_ && s != ir_) return;
    const AVStream* st = ctx_->streams[s];
    const int64_t ts = packet_->pts != AV_NOPTS_VALUE ? packet_->pts : packet_->dts;
    if (ts == AV_NOPTS_VALUE) {
      warnings_.push_back(path_ + ": a " + (s == depth_ ? "depth" : "IR") +
                          " block without a timestamp, left out");
      return;
    }
    const double t = ts * av_q2d(st->time_base) + start_offset_s_;
    const int w = st->codecpar->width, h = st->codecpar->height;
    const size_t bytes = static_cast<size_t>(w) * h * 2;
    if (static_cast<size_t>(packet_->size) != bytes) {
      // The last block of a file cut short is cut too.
      if (static_cast<size_t>(packet_->size) < bytes && (packet_->flags & AV_PKT_FLAG_CORRUPT)) {
        cut_short(cut_reason_.empty() ? "its last block is incomplete" : cut_reason_);
        ended_ = true;
        return;
      }
      fail(path_, std::string(s == depth_ ? "depth" : "IR") + " frame at " + fmt_s(t) + " has " +
                      std::to_string(packet_->size) + " bytes, expected " + std::to_string(bytes) +
                      " (" + std::to_string(w) + "×" + std::to_string(h) + " × 16 bit)");
    }
    std::vector<uint16_t> v(static_cast<size_t>(w) * h);
    const uint8_t* d = packet_->data;
    for (size_t i = 0; i < v.size(); ++i)
      v[i] = static_cast<uint16_t>((d[2 * i] << 8) | d[2 * i + 1]);  // big-endian
    if (s == depth_) {
      if (have_last_ && !(t > last_t_)) {
        warnings_.push_back(path_ + ": depth frame at " + fmt_s(t) + " is not after the one at " +
                            fmt_s(last_t_) + ": dropped");
        return;
      }
      have_last_ = true;
      last_t_ = t;
      Frame f;
      f.camera = 0;
      f.t_s = t;
      f.depth.width = w;
      f.depth.height = h;
      f.depth.mm = std::move(v);
      pending_.push_back(std::move(f));
    } else {
      for (Frame& f : pending_)
        if (!f.ir && std::abs(f.t_s - t) < 1e-6) {
          GreyImage g;
          g.width = w;
          g.height = h;
          g.bits = 16;
          g.values = std::move(v);
          f.ir = std::move(g);
          break;
        }
    }
  }

  void cut_short(const std::string& why) {
    warnings_.push_back(path_ + ": " + why + " after " +
                        std::to_string(emitted_ + pending_.size()) + " depth frames" +
                        (have_last_ ? ", the last at " + fmt_s(last_t_) : std::string()) +
                        "; the recording may be cut short");
  }

  std::string path_, cut_reason_;
  RecordingOptions options_;
  std::unique_ptr<AVFormatContext, CloseInput> ctx_;
  std::unique_ptr<AVPacket, FreePacket> packet_;
  int depth_ = -1, ir_ = -1;
  double start_offset_s_ = 0;
  int64_t size_hint_ = -1, emitted_ = 0;
  std::vector<CameraInfo> cameras_;
  std::vector<std::string> warnings_;
  std::deque<Frame> pending_;
  bool ended_ = false, have_last_ = false;
  double last_t_ = 0;
};

}  // namespace

std::unique_ptr<FrameSource> open_mkv_recording(const std::string& path,
                                                const RecordingOptions& options) {
  return std::make_unique<MkvSource>(path, options);
}

}  // namespace breathcam
