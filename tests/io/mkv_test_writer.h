#pragma once
// Test-only: writes a small Matroska file in the Azure Kinect recorder's
// layout with libavformat (16-bit big-endian raw tracks titled DEPTH / IR,
// K4A_DEPTH_MODE, K4A_START_OFFSET_NS, a calibration.json attachment), so
// that the reader's cases can be made on purpose.
extern "C" {
#include <libavformat/avformat.h>
}

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace breathcam::test {

struct MkvTrack {
  std::string title = "DEPTH";  // DEPTH, IR, COLOR…
  int width = 640, height = 576;
  uint32_t tag = MKTAG('b', '1', '6', 'g');
  std::string depth_mode = "NFOV_UNBINNED";  // K4A_DEPTH_MODE (DEPTH only)
};

struct MkvPacket {
  int track = 0;
  int64_t pts_us = 0;
  std::vector<uint16_t> values;  // width × height, written big-endian
};

inline void write_test_mkv(const std::string& path, const std::vector<MkvTrack>& tracks,
                           const std::vector<MkvPacket>& packets, const std::string& calibration,
                           int64_t start_offset_ns = 0) {
  AVFormatContext* ctx = nullptr;
  if (avformat_alloc_output_context2(&ctx, nullptr, "matroska", path.c_str()) < 0)
    throw std::runtime_error("no matroska muxer");
  av_dict_set(&ctx->metadata, "K4A_START_OFFSET_NS", std::to_string(start_offset_ns).c_str(), 0);
  for (const MkvTrack& t : tracks) {
    AVStream* st = avformat_new_stream(ctx, nullptr);
    st->time_base = {1, 1000000};
    st->codecpar->codec_type = AVMEDIA_TYPE_VIDEO;
    st->codecpar->codec_id = AV_CODEC_ID_RAWVIDEO;
    st->codecpar->codec_tag = t.tag;
    st->codecpar->width = t.width;
    st->codecpar->height = t.height;
    st->codecpar->format = AV_PIX_FMT_GRAY16BE;
    av_dict_set(&st->metadata, "title", t.title.c_str(), 0);
    if (t.title == "DEPTH") av_dict_set(&st->metadata, "K4A_DEPTH_MODE", t.depth_mode.c_str(), 0);
  }
  if (!calibration.empty()) {
    AVStream* st = avformat_new_stream(ctx, nullptr);
    st->codecpar->codec_type = AVMEDIA_TYPE_ATTACHMENT;
    st->codecpar->codec_id = AV_CODEC_ID_TEXT;
    st->codecpar->extradata =
        static_cast<uint8_t*>(av_mallocz(calibration.size() + AV_INPUT_BUFFER_PADDING_SIZE));
    std::copy(calibration.begin(), calibration.end(), st->codecpar->extradata);
    st->codecpar->extradata_size = static_cast<int>(calibration.size());
    av_dict_set(&st->metadata, "filename", "calibration.json", 0);
    av_dict_set(&st->metadata, "mimetype", "application/octet-stream", 0);
  }
  if (avio_open(&ctx->pb, path.c_str(), AVIO_FLAG_WRITE) < 0)
    throw std::runtime_error("cannot write " + path);
  // The recorder stores raw frames as VFW (V_MS/VFW/FOURCC) tracks.
  AVDictionary* opts = nullptr;
  av_dict_set(&opts, "allow_raw_vfw", "1", 0);
  int r = avformat_init_output(ctx, &opts);
  av_dict_free(&opts);
  if (r < 0) throw std::runtime_error("output not initialised");
  // The muxer's initialisation clears a FourCC it has no table entry for;
  // the recorder's b16g goes into the BITMAPINFOHEADER all the same.
  for (size_t i = 0; i < tracks.size(); ++i) {
    ctx->streams[i]->codecpar->codec_tag = tracks[i].tag;
    ctx->streams[i]->codecpar->bits_per_coded_sample = 16;
  }
  r = avformat_write_header(ctx, nullptr);
  if (r < 0) throw std::runtime_error("header not written");
  for (const MkvPacket& p : packets) {
    std::vector<uint8_t> bytes(2 * p.values.size());
    for (size_t i = 0; i < p.values.size(); ++i)
      bytes[2 * i] = p.values[i] >> 8, bytes[2 * i + 1] = p.values[i] & 0xff;
    AVPacket* pkt = av_packet_alloc();
    av_new_packet(pkt, static_cast<int>(bytes.size()));
    std::copy(bytes.begin(), bytes.end(), pkt->data);
    pkt->stream_index = p.track;
    const AVRational us{1, 1000000};
    pkt->pts = pkt->dts = av_rescale_q(p.pts_us, us, ctx->streams[p.track]->time_base);
    pkt->flags |= AV_PKT_FLAG_KEY;
    if (av_write_frame(ctx, pkt) < 0) throw std::runtime_error("packet not written");
    av_packet_free(&pkt);
  }
  av_write_trailer(ctx);
  avio_closep(&ctx->pb);
  avformat_free_context(ctx);
}

}  // namespace breathcam::test
