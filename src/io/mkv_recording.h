#pragma once
/// An Azure Kinect recording (Matroska, as k4arecorder writes it; Orbbec
/// Femto Bolt / Mega through Orbbec's K4A wrapper write the same) as a frame
/// source of one camera, read with FFmpeg's libavformat.
///
/// Read: the DEPTH track (`b16g`: 16-bit big-endian millimetres, 0 = none),
/// the IR track when there is one (`b16g`, 16-bit; attached to the depth
/// frame of the same capture, i.e. the same timestamp), the
/// `calibration.json` attachment (io/k4a_calibration.h: the depth camera's
/// intrinsics for the track's K4A_DEPTH_MODE), and each block's timestamp.
/// Not read: colour, IMU, the extrinsics between the device's cameras.
///
/// Time: Frame::t_s is the device timestamp in seconds as the SDK's
/// playback reports it, the block's timestamp plus the recording's
/// K4A_START_OFFSET_NS. Depth frames whose time is not after the previous
/// one's are dropped, with a warning. A file cut short (a recorder that
/// crashed leaves no index, or a last block cut in half) yields the
/// complete frames before the cut and a warning naming the file and where
/// it ends.
///
/// Errors (breathcam::Error, naming the file): not a Matroska file, no
/// depth track, a depth track in another format, no calibration attachment
/// (or one that does not parse), a frame of the wrong size.
#include <memory>
#include <string>

#include "io/frame_source.h"
#include "io/recording.h"

namespace breathcam {

std::unique_ptr<FrameSource> open_mkv_recording(const std::string& path,
                                                const RecordingOptions& options = {});

}  // namespace breathcam
