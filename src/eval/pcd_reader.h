#pragma once
// Reading a PCD file through libkdes_pcd.so (src/pcd_reader/), loaded on first use: see
// that module for why. Private to the eval layer (pcd_frame.cpp).
#include <pcl/PCLPointCloud2.h>

#include <string>

namespace kdes::eval::detail {

/// Reads `path` into `cloud`: an empty string, or why the file could not be read. Throws
/// std::runtime_error naming the module and where it was looked for when it cannot be loaded.
std::string readPcdBlob(const std::string& path, pcl::PCLPointCloud2& cloud);

}  // namespace kdes::eval::detail
