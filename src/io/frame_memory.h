#pragma once
/// Memory policy for a process that streams frames: breathcam allocates and
/// frees images of 0.3–1 MB at the cameras' rate (decoded PNGs, demuxed MKV
/// blocks). glibc serves blocks that size with mmap and returns them with
/// munmap, so every frame costs fresh, zero-filled pages: reading an Azure
/// Kinect recording went 30 × slower that way (docs/recordings.md), and
/// `process` spent 1.3–1.8 s of a 12–15 s run in the kernel. Called once at
/// the start of main(): such blocks stay on the heap and are reused.
namespace breathcam {

/// Raises glibc's mmap threshold to 32 MiB (its largest), its trim threshold
/// to 256 MiB and its top pad to 64 MiB (mallopt; the pad is what counts:
/// without it the heap still grows and shrinks by a frame at a time); no
/// effect on other C libraries.
void keep_frames_on_heap();

}  // namespace breathcam
