#pragma once
/// \file
/// Limits every reader applies, so that what a run costs follows what its files hold.

namespace mot3d::io {

/// The largest frame number the readers take (labels, results, detections, seqmaps). Evaluation, tracking
/// and rendering walk every frame of a sequence's span, empty ones too, so a file of two lines with frames
/// 0 and 10^8 would cost gigabytes (12 GB, then std::bad_alloc); with this limit it costs at most about a
/// second and 300 MB (`mot3d eval` of a file with frames 0 and 999,999). KITTI's
/// sequences have at most 1,200 frames; 10^6 frames are 28 hours at 10 Hz. A larger frame is bad input.
inline constexpr int kMaxFrame = 999'999;

}  // namespace mot3d::io
