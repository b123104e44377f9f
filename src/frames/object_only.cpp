#include "kdes/frames/object_only.h"

#include <opencv2/imgproc.hpp>

#include <stdexcept>

namespace kdes::frames {

RGBDFrame objectOnlyFrame(const RGBDFrame& frame, int margin, int erosion) {
  if (margin < 0) throw std::invalid_argument("objectOnlyFrame: negative margin " + std::to_string(margin));
  if (erosion < 0) throw std::invalid_argument("objectOnlyFrame: negative erosion " + std::to_string(erosion));
  if (frame.mask.size() != frame.depth.size() || frame.mask.type() != CV_8UC1)
    throw std::invalid_argument("objectOnlyFrame: the mask must be CV_8UC1 of the depth's size");
  const cv::Mat silhouette = (frame.mask != 0) & (frame.depth > 0);  // 255 on the object's pixels
  // The crop's extent is the box of the silhouette before erosion: a mask shifted by one
  // pixel (the dataset's PCDs) then gives the same size, where the eroded shapes differ.
  const cv::Rect box = cv::boundingRect(silhouette);
  cv::Mat object = silhouette.clone();
  if (erosion > 0)  // pixels beyond the crop are missing (a constant 0 border)
    cv::erode(silhouette, object, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(3, 3)), cv::Point(-1, -1),
              erosion, cv::BORDER_CONSTANT, cv::Scalar(0));
  if (box.area() == 0 || cv::countNonZero(object) == 0)
    throw FrameError(FrameError::Kind::NoDepth, frame.id.name(),
                     erosion > 0 ? "no pixel of the mask with a depth reading is left after eroding its boundary by " +
                                       std::to_string(erosion) + " px"
                                 : std::string("no pixel has both the mask and a depth reading"));

  RGBDFrame out;
  out.id = frame.id;
  out.has_location = frame.has_location;
  out.warnings = frame.warnings;
  out.top_left = frame.top_left + box.tl() - cv::Point(margin, margin);
  const cv::Size size(box.width + 2 * margin, box.height + 2 * margin);
  const cv::Rect inner(margin, margin, box.width, box.height);
  const cv::Mat object_box = object(box);
  out.mask = cv::Mat(size, CV_8UC1, cv::Scalar(0));
  object_box.copyTo(out.mask(inner));
  out.depth = cv::Mat(size, CV_16UC1, cv::Scalar(0));
  frame.depth(box).copyTo(out.depth(inner), object_box);
  if (!frame.color.empty()) {
    out.color = cv::Mat(size, CV_8UC3, cv::Scalar(0, 0, 0));
    frame.color(box).copyTo(out.color(inner), object_box);
  }
  return out;
}

}  // namespace kdes::frames
