#pragma once
// A frame reduced to its object: what a segmented point cloud of the same view holds.
//
// The object's pixels are those with the mask set and a depth reading (a segmented cloud
// has a point exactly there), eroded by `erosion` pixels (3 x 3 square, pixels beyond the
// crop count as missing): a silhouette's boundary pixels are the unreliable ones (mixed
// depth at the object's edge; the dataset's PCD export shifts the mask by one pixel, so
// a PCD's boundary holds background pixels, rgbd-object-pcd-sample/SOURCE.md). With one
// pixel of erosion a mask shifted by one pixel keeps only pixels of the object itself.
// Every other pixel becomes missing: depth 0, colour black
// (0, 0, 0), mask 0 -- the values geometry::frameFromCloud gives pixels without a point.
// The crop is then cut to the bounding box of the object's pixels before erosion plus
// `margin` pixels on every side (a mask shifted by one pixel, as in the dataset's PCDs,
// then mostly gives the same size, where the eroded shapes differ), padded with missing
// pixels where it reaches beyond the crop; the top-left corner moves with it, so
// back-projection places every pixel where it was.
//
// So a PNG crop and the cloud of the same view give the same frame whatever background
// and margin the crop had: the same size (the colour resize rule and the EMK pyramid
// depend on it), the same centred patch grid on the object, the same pixels (up to the
// boundary the erosion takes). Without erosion, applying it twice changes nothing.
#include "kdes/frames/rgbd_frame.h"

namespace kdes::frames {

/// \brief The frame's object only (see above), in a crop of its bounding box plus `margin`.
/// \param frame the frame (colour may be empty; the mask must have the depth's size).
/// \param margin pixels of missing values around the object's bounding box (>= 0).
/// \param erosion pixels removed from the silhouette's boundary (>= 0; 0 keeps it).
/// \return the object-only frame (id, has_location and warnings kept).
/// \throws std::invalid_argument for a negative margin or erosion or a mask of another size than the
/// depth; FrameError (NoDepth) when no pixel has both the mask and a depth reading.
RGBDFrame objectOnlyFrame(const RGBDFrame& frame, int margin, int erosion = 0);

}  // namespace kdes::frames
