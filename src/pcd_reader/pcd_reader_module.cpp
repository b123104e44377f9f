// libkdes_pcd.so: the PCD file reader, a module that libkdes loads (dlopen) the first time
// a program reads a .pcd file (eval/pcd_frame, through src/eval/pcd_reader.cpp).
//
// Why a module: pcl::io::loadPCDFile lives in libpcl_io, which brings VTK, Boost and
// about 60 other shared libraries; linked into libkdes they were loaded, relocated and
// initialised at every start of every kdes program, although only kdes_predict (and the
// Python module) ever read a PCD file, and only when given one. The module is built and
// installed next to libkdes.so.
#include <pcl/PCLPointCloud2.h>
#include <pcl/io/pcd_io.h>

#include <cstdio>

extern "C" __attribute__((visibility("default"))) int kdes_read_pcd_v1(const char* path, void* cloud,
                                                                      char* message, unsigned long size) {
  auto* blob = static_cast<pcl::PCLPointCloud2*>(cloud);
  try {
    pcl::PCDReader reader;
    if (reader.read(path, *blob) < 0) {
      std::snprintf(message, size, "not a readable PCD file");
      return 1;
    }
    return 0;
  } catch (const std::exception& e) {
    std::snprintf(message, size, "not a readable PCD file (%s)", e.what());
    return 1;
  }
}
