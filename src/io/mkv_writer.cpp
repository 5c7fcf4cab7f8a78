#include "io/mkv_writer.h"

extern "C" {
#include <libavformat/avformat.h>
#include <libavutil/error.h>
}

#include <cmath>

#include "io/error.h"
#include "io/k4a_calibration.h"

namespace breathcam {

struct MkvWriter::Impl {
  std::string path;
  AVFormatContext* ctx = nullptr;
  int width = 0, height = 0;
  bool with_ir = false, open = false;
  int64_t start_us = 0;

  ~Impl() {
    if (!ctx) return;
    if (ctx->pb) avio_closep(&ctx->pb);
    avformat_free_context(ctx);
  }

  void check(int r, const std::string& what) const {
    if (r >= 0) return;
    char buf[AV_ERROR_MAX_STRING_SIZE] = {};
    av_strerror(r, buf, sizeof buf);
    fail(path, what + ": " + buf);
  }

  void write(int stream, int64_t pts_us, const std::vector<uint16_t>& v) {
    AVPacket* pkt = av_packet_alloc();
    if (!pkt) fail(path, "out of memory");
    struct Free {
      AVPacket* p;
      ~Free() { av_packet_free(&p); }
    } free_pkt{pkt};
    check(av_new_packet(pkt, static_cast<int>(2 * v.size())), "cannot allocate a block");
    for (size_t i = 0; i < v.size(); ++i) {
      pkt->data[2 * i] = static_cast<uint8_t>(v[i] >> 8);  // big-endian
      pkt->data[2 * i + 1] = static_cast<uint8_t>(v[i] & 0xff);
    }
    pkt->stream_index = stream;
    pkt->pts = pkt->dts = av_rescale_q(pts_us, {1, 1000000}, ctx->streams[stream]->time_base);
    pkt->flags |= AV_PKT_FLAG_KEY;
    check(av_write_frame(ctx, pkt), "cannot write a block");
  }
};

MkvWriter::MkvWriter(const std::string& path, const Intrinsics& K, bool with_ir, double start_s)
    : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.path = path;
  m.width = K.width;
  m.height = K.height;
  m.with_ir = with_ir;
  m.start_us = std::llround(start_s * 1e6);
  const std::string mode = k4a_depth_mode_for(K.width, K.height);
  if (mode.empty())
    fail(path,
         "an Azure Kinect recording's depth is 640×576, 320×288, 512×512 or 1024×1024, "
         "not " +
             std::to_string(K.width) + "×" + std::to_string(K.height));
  const std::string calibration = k4a_calibration_json(K);
  m.check(avformat_alloc_output_context2(&m.ctx, nullptr, "matroska", path.c_str()),
          "cannot create a Matroska file");
  av_dict_set(&m.ctx->metadata, "title", "Azure Kinect", 0);
  av_dict_set(&m.ctx->metadata, "K4A_START_OFFSET_NS", std::to_string(m.start_us * 1000).c_str(),
              0);
  av_dict_set(&m.ctx->metadata, "K4A_WIRED_SYNC_MODE", "STANDALONE", 0);
  for (const char* title : {"DEPTH", "IR"}) {
    if (std::string(title) == "IR" && !with_ir) break;
    AVStream* st = avformat_new_stream(m.ctx, nullptr);
    if (!st) fail(path, "out of memory");
    st->time_base = {1, 1000000};
    st->codecpar->codec_type = AVMEDIA_TYPE_VIDEO;
    st->codecpar->codec_id = AV_CODEC_ID_RAWVIDEO;
    st->codecpar->width = K.width;
    st->codecpar->height = K.height;
    st->codecpar->format = AV_PIX_FMT_GRAY16BE;
    av_dict_set(&st->metadata, "title", title, 0);
    if (std::string(title) == "DEPTH")
      av_dict_set(&st->metadata, "K4A_DEPTH_MODE", mode.c_str(), 0);
    else
      av_dict_set(&st->metadata, "K4A_IR_MODE", "ACTIVE", 0);
  }
  AVStream* att = avformat_new_stream(m.ctx, nullptr);
  if (!att) fail(path, "out of memory");
  att->codecpar->codec_type = AVMEDIA_TYPE_ATTACHMENT;
  att->codecpar->codec_id = AV_CODEC_ID_TEXT;
  att->codecpar->extradata =
      static_cast<uint8_t*>(av_mallocz(calibration.size() + AV_INPUT_BUFFER_PADDING_SIZE));
  if (!att->codecpar->extradata) fail(path, "out of memory");
  std::copy(calibration.begin(), calibration.end(), att->codecpar->extradata);
  att->codecpar->extradata_size = static_cast<int>(calibration.size());
  av_dict_set(&att->metadata, "filename", "calibration.json", 0);
  av_dict_set(&att->metadata, "mimetype", "application/octet-stream", 0);
  m.check(avio_open(&m.ctx->pb, path.c_str(), AVIO_FLAG_WRITE), "cannot open for writing");
  AVDictionary* opts = nullptr;
  av_dict_set(&opts, "allow_raw_vfw", "1", 0);  // the recorder's raw VFW tracks
  const int r = avformat_init_output(m.ctx, &opts);
  av_dict_free(&opts);
  m.check(r, "cannot start the recording");
  // The muxer clears a FourCC it has no table entry for; the recorder's b16g
  // goes into the BITMAPINFOHEADER all the same.
  for (int s = 0; s < (with_ir ? 2 : 1); ++s) {
    m.ctx->streams[s]->codecpar->codec_tag = MKTAG('b', '1', '6', 'g');
    m.ctx->streams[s]->codecpar->bits_per_coded_sample = 16;
  }
  m.check(avformat_write_header(m.ctx, nullptr), "cannot write the header");
  m.open = true;
}

MkvWriter::~MkvWriter() = default;

void MkvWriter::add(const Frame& f) {
  Impl& m = *impl_;
  if (!m.open) fail(m.path, "the recording is finished");
  if (f.depth.width != m.width || f.depth.height != m.height)
    fail(m.path, "frame " + std::to_string(f.index) + " is " + std::to_string(f.depth.width) + "×" +
                     std::to_string(f.depth.height) + ", the recording " + std::to_string(m.width) +
                     "×" + std::to_string(m.height));
  const int64_t pts = std::llround(f.t_s * 1e6) - m.start_us;
  m.write(0, pts, f.depth.mm);
  if (m.with_ir) {
    if (!f.ir || f.ir->width != m.width || f.ir->height != m.height)
      fail(m.path, "frame " + std::to_string(f.index) + " has no IR image of the depth's size");
    m.write(1, pts, f.ir->values);
  }
}

void MkvWriter::finish() {
  Impl& m = *impl_;
  if (!m.open) return;
  m.open = false;
  m.check(av_write_trailer(m.ctx), "cannot finish the recording");
  m.check(avio_closep(&m.ctx->pb), "cannot close");
}

}  // namespace breathcam
