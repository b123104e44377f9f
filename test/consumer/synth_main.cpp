// Uses the installed kdes::synth (libkdes_synth.so): renders one ideal sphere frame.
#include <kdes/synth/render.h>

#include <opencv2/core.hpp>
#include <iostream>

int main() {
  kdes::synth::ObjectSpec sphere;  // radius 5 cm, seen from 0.9 m
  const kdes::frames::RGBDFrame frame =
      kdes::synth::renderFrame(sphere, kdes::synth::CameraPose(), 1, kdes::synth::RenderOptions::ideal());
  std::cout << "synth category=" << frame.id.category << " object_pixels=" << cv::countNonZero(frame.mask)
            << " depth_type16u=" << (frame.depth.type() == CV_16UC1) << "\n";
  return 0;
}
