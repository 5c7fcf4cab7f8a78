#include "net/frame_wire.h"

#include <cstring>

#include "io/detail/json_formats.h"
#include "io/error.h"

namespace breathcam::net {

namespace {

std::string u16le(const std::vector<uint16_t>& v) {
  std::string s(v.size() * 2, '\0');
  for (size_t i = 0; i < v.size(); ++i) {
    s[2 * i] = static_cast<char>(v[i] & 0xff);
    s[2 * i + 1] = static_cast<char>(v[i] >> 8);
  }
  return s;
}

std::vector<uint16_t> from_u16le(const std::string& s) {
  std::vector<uint16_t> v(s.size() / 2);
  const auto* p = reinterpret_cast<const uint8_t*>(s.data());
  for (size_t i = 0; i < v.size(); ++i)
    v[i] = static_cast<uint16_t>(p[2 * i] | (p[2 * i + 1] << 8));
  return v;
}

}  // namespace

std::vector<std::string> encode_frame(const WireFrame& f) {
  const size_t pixels = static_cast<size_t>(f.depth.width) * f.depth.height;
  if (f.depth.mm.size() != pixels)
    throw Error("frame " + std::to_string(f.seq) + " of " + f.camera + ": depth holds " +
                std::to_string(f.depth.mm.size()) + " values for " + std::to_string(f.depth.width) +
                "×" + std::to_string(f.depth.height));
  detail::json h;
  h["format"] = "breathcam-frame";
  h["version"] = kWireVersion;
  h["camera"] = f.camera;
  h["run"] = f.run;
  h["seq"] = f.seq;
  h["t_s"] = f.t_s;
  h["intrinsics"] = detail::intrinsics_to_json(f.intrinsics);
  h["depth"] = {{"width", f.depth.width}, {"height", f.depth.height}, {"encoding", "u16le_mm"}};
  if (f.ir) h["ir"] = {{"width", f.ir->width}, {"height", f.ir->height}, {"bits", f.ir->bits}};
  std::vector<std::string> parts = {kFrameTopic, h.dump(), u16le(f.depth.mm)};
  if (f.ir) {
    if (f.ir->bits == 8) {
      std::string b(f.ir->values.size(), '\0');
      for (size_t i = 0; i < b.size(); ++i) b[i] = static_cast<char>(f.ir->values[i] & 0xff);
      parts.push_back(std::move(b));
    } else {
      parts.push_back(u16le(f.ir->values));
    }
  }
  return parts;
}

WireFrame decode_frame(const std::vector<std::string>& parts, const std::string& from) {
  auto bad = [&](const std::string& what) -> Error { return Error(from + ": " + what); };
  if (parts.size() < 3 || parts.size() > 4)
    throw bad("a frame message has 3 or 4 parts, this one " + std::to_string(parts.size()));
  if (parts[0] != kFrameTopic)
    throw bad("not a breathcam frame (topic \"" + parts[0].substr(0, 40) + "\")");
  detail::json h;
  try {
    h = detail::json::parse(parts[1]);
  } catch (const std::exception& e) {
    throw bad(std::string("frame header is not JSON: ") + e.what());
  }
  WireFrame f;
  try {
    if (h.value("format", "") != "breathcam-frame")
      throw bad("frame header's format is not breathcam-frame");
    if (h.at("version").get<int>() != kWireVersion)
      throw bad("wire format version " + h.at("version").dump() + ", this breathcam reads " +
                std::to_string(kWireVersion));
    f.camera = h.at("camera").get<std::string>();
    f.run = h.at("run").get<std::string>();
    f.seq = h.at("seq").get<uint64_t>();
    f.t_s = h.at("t_s").get<double>();
    f.intrinsics = detail::intrinsics_from_json(h.at("intrinsics"), from, "intrinsics.");
    f.depth.width = h.at("depth").at("width").get<int>();
    f.depth.height = h.at("depth").at("height").get<int>();
    if (h.at("depth").value("encoding", "") != "u16le_mm")
      throw bad("depth encoding is not u16le_mm");
    if (h.contains("ir")) {
      GreyImage ir;
      ir.width = h["ir"].at("width").get<int>();
      ir.height = h["ir"].at("height").get<int>();
      ir.bits = h["ir"].at("bits").get<int>();
      if (ir.bits != 8 && ir.bits != 16) throw bad("IR of " + std::to_string(ir.bits) + " bits");
      f.ir = ir;
    }
  } catch (const Error&) {
    throw;
  } catch (const std::exception& e) {
    throw bad(std::string("frame header: ") + e.what());
  }
  const std::string what = f.camera + " frame " + std::to_string(f.seq);
  if (f.depth.width <= 0 || f.depth.height <= 0 || f.depth.width > 16384 || f.depth.height > 16384)
    throw bad(what + ": depth of " + std::to_string(f.depth.width) + "×" +
              std::to_string(f.depth.height));
  if (f.depth.width != f.intrinsics.width || f.depth.height != f.intrinsics.height)
    throw bad(what + ": depth " + std::to_string(f.depth.width) + "×" +
              std::to_string(f.depth.height) + " but intrinsics " +
              std::to_string(f.intrinsics.width) + "×" + std::to_string(f.intrinsics.height));
  const size_t pixels = static_cast<size_t>(f.depth.width) * f.depth.height;
  if (parts[2].size() != 2 * pixels)
    throw bad(what + ": depth part of " + std::to_string(parts[2].size()) + " bytes, expected " +
              std::to_string(2 * pixels));
  f.depth.mm = from_u16le(parts[2]);
  if (f.ir) {
    if (f.ir->width != f.depth.width || f.ir->height != f.depth.height)
      throw bad(what + ": IR " + std::to_string(f.ir->width) + "×" + std::to_string(f.ir->height) +
                " is not the depth's size");
    if (parts.size() != 4) throw bad(what + ": the header announces IR, the message has none");
    const size_t want = pixels * (f.ir->bits == 8 ? 1 : 2);
    if (parts[3].size() != want)
      throw bad(what + ": IR part of " + std::to_string(parts[3].size()) + " bytes, expected " +
                std::to_string(want));
    if (f.ir->bits == 8)
      f.ir->values.assign(reinterpret_cast<const uint8_t*>(parts[3].data()),
                          reinterpret_cast<const uint8_t*>(parts[3].data()) + want);
    else
      f.ir->values = from_u16le(parts[3]);
  } else if (parts.size() == 4) {
    throw bad(what + ": an IR part the header does not announce");
  }
  return f;
}

}  // namespace breathcam::net
