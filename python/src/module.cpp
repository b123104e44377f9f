// The kdes Python module (pybind11): frames, the descriptor classes, back-projection.
// The pipeline side (extractor, recogniser, feature store, training) is in pipeline.cpp.
// NumPy arrays returned by kdes are read-only views of the C++ objects' memory (no copy);
// long calls release the GIL; C++ exceptions become Python exceptions with their message
// (std::invalid_argument: ValueError; kdes.FrameError and kdes.ModelFileError derive from
// RuntimeError).
#include <opencv2/imgproc.hpp>
#include <filesystem>

#include "common.h"
#include "kdes/features/covariance_descriptor.h"
#include "kdes/geometry/back_projection.h"
#include "kdes/image/color_kdes.h"
#include "kdes/image/gradient_kdes.h"
#include "kdes/image/lbp_kdes.h"
#include "kdes/frames/frame_error.h"
#include "kdes/io/model_archive.h"
#include "kdes/pipeline/extractor.h"
#include "kdes/version.h"

namespace kdes::python {
namespace {

using Frame = frames::RGBDFrame;

py::object matArray(const cv::Mat& m, py::handle owner, bool bgr_to_rgb = false) {
  if (m.empty()) return py::none();
  const auto rows = static_cast<py::ssize_t>(m.rows), cols = static_cast<py::ssize_t>(m.cols);
  const auto step = static_cast<py::ssize_t>(m.step[0]);
  switch (m.type()) {
    case CV_16UC1: return view(m.ptr<std::uint16_t>(), {rows, cols}, {step, 2}, owner);
    case CV_8UC1: return view(m.ptr<std::uint8_t>(), {rows, cols}, {step, 1}, owner);
    case CV_8UC3:
      // BGR in memory; RGB as a view with a negative channel stride (no copy).
      if (bgr_to_rgb) return view(m.ptr<std::uint8_t>() + 2, {rows, cols, 3}, {step, 3, -1}, owner);
      return view(m.ptr<std::uint8_t>(), {rows, cols, 3}, {step, 3, 1}, owner);
    default: throw std::runtime_error("unexpected image type");
  }
}

/// An RGB (H, W, 3) uint8 array -> a BGR cv::Mat (a copy: OpenCV's channel order).
cv::Mat bgrFromRgb(const py::array& rgb, const char* what) {
  if (!py::isinstance<py::array_t<std::uint8_t>>(rgb))
    throw py::value_error(std::string(what) + ": expected dtype uint8, got " + std::string(py::str(rgb.dtype())));
  // Any strides (e.g. Frame.rgb, a view of BGR memory): a contiguous copy first if needed.
  const auto c = py::array_t<std::uint8_t, py::array::c_style | py::array::forcecast>::ensure(rgb);
  cv::Mat out;
  cv::cvtColor(matView<std::uint8_t>(c, 3, what), out, cv::COLOR_RGB2BGR);
  return out;
}

/// The image a descriptor is given: (H, W) uint16 depth (mm) or uint8 grey, or (H, W, 3)
/// uint8 RGB (converted to OpenCV's BGR).
cv::Mat imageArg(const py::array& a, const char* what) {
  if (a.ndim() == 3) return bgrFromRgb(a, what);
  if (py::isinstance<py::array_t<std::uint16_t>>(a)) return matView<std::uint16_t>(a, 1, what);
  return matView<std::uint8_t>(a, 1, what);
}

py::object localDescriptors(LocalDescriptors&& d) {
  PyLocalDescriptors p{std::make_shared<LocalDescriptors>(std::move(d))};
  return py::cast(std::move(p));
}

template <typename Descriptor, typename Params>
void bindImageDescriptor(py::module_& m, const char* name, const char* section,
                         Params pipeline::PipelineConfig::*member, const char* doc) {
  py::class_<Descriptor>(m, name, doc)
      .def(py::init([section, member](const py::kwargs& kw) { return Descriptor(configWith(section, kw).*member); }),
           (std::string("Keyword arguments: the parameters of the \"") + section +
            "\" section of a kdes config (docs/pipeline.md), over the package defaults.")
               .c_str())
      .def(
          "compute",
          [](const Descriptor& self, const py::array& image, const py::object& mask) {
            const cv::Mat img = imageArg(image, "image");
            const cv::Mat msk = mask.is_none() ? cv::Mat() : matView<std::uint8_t>(mask.cast<py::array>(), 1, "mask");
            LocalDescriptors out;
            {
              py::gil_scoped_release release;
              self.compute(img, msk, out);
            }
            return localDescriptors(std::move(out));
          },
          py::arg("image"), py::arg("mask") = py::none(),
          "Dense descriptors of a depth map ((H, W) uint16, mm) or an image ((H, W, 3) uint8 RGB, or (H, W) "
          "uint8 grey); returns LocalDescriptors (.features (N, dim) float32, .positions (N, 2)).");
}

/// An organised cloud from (H, W, 3) float32, or (N, 3) with height and width.
pcl::PointCloud<pcl::PointXYZRGB>::Ptr cloudArg(const py::array& points, int height, int width) {
  if (!py::isinstance<py::array_t<float>>(points)) throw py::value_error("points: expected dtype float32");
  if (!(points.flags() & py::array::c_style)) throw py::value_error("points: the array must be C-contiguous");
  py::ssize_t H = 0, W = 0;
  if (points.ndim() == 3 && points.shape(2) == 3) {
    H = points.shape(0), W = points.shape(1);
  } else if (points.ndim() == 2 && points.shape(1) == 3) {
    if (height <= 0 || width <= 0 || static_cast<py::ssize_t>(height) * width != points.shape(0))
      throw py::value_error("points: an (N, 3) array needs height and width with height * width = N (an organised cloud)");
    H = height, W = width;
  } else {
    throw py::value_error("points: expected (H, W, 3) or (N, 3) float32 (metres, camera axes, NaN = no reading)");
  }
  auto cloud = std::make_shared<pcl::PointCloud<pcl::PointXYZRGB>>(static_cast<std::uint32_t>(W), static_cast<std::uint32_t>(H));
  const float* p = static_cast<const float*>(points.data());
  bool dense = true;
  for (std::size_t i = 0; i < cloud->size(); ++i) {
    auto& q = (*cloud)[i];
    q.x = p[3 * i], q.y = p[3 * i + 1], q.z = p[3 * i + 2];
    dense = dense && std::isfinite(q.x) && std::isfinite(q.y) && std::isfinite(q.z);
  }
  cloud->is_dense = dense;
  return cloud;
}

/// One C++ type per Python class (pybind11 registers a type once).
template <pipeline::DescriptorType Type>
struct CloudDescriptor {
  pipeline::DescriptorType type;
  pipeline::PipelineConfig config;
};

template <pipeline::DescriptorType type>
void bindCloudDescriptor(py::module_& m, const char* name, const char* doc) {
  using CD = CloudDescriptor<type>;
  const std::string section = pipeline::descriptorName(type);
  py::class_<CD>(m, name, doc)
      .def(py::init([section](const py::kwargs& kw) {
             py::dict params(kw);
             pipeline::PipelineConfig c;
             nlohmann::json j = nlohmann::json::object();
             if (params.contains("seed")) {  // the descriptors' sampling seed (config "seed")
               j["seed"] = params["seed"].cast<std::uint64_t>();
               PyDict_DelItemString(params.ptr(), "seed");
             }
             if (params.size() > 0) j[section] = toJson(params);
             return CD{type, pipeline::configFromJson(j)};
           }),
           ("Keyword arguments: the \"" + section + "\" section of a kdes config (docs/pipeline.md), and seed.").c_str())
      .def(
          "compute",
          [](const CD& self, const py::array& points, int height, int width) {
            const auto cloud = cloudArg(points, height, width);
            LocalDescriptors out;
            {
              py::gil_scoped_release release;
              out = pipeline::cloudDescriptors(self.type, cloud, self.config);
            }
            return localDescriptors(std::move(out));
          },
          py::arg("points"), py::arg("height") = 0, py::arg("width") = 0,
          "Descriptors on the dense grid of an organised cloud: (H, W, 3) float32, or (N, 3) with height and "
          "width (metres, camera axes: X right, Y down, Z forward; NaN where no reading), as back_project gives.");
}

}  // namespace

void bindFrames(py::module_& m) {
  py::class_<Frame, std::shared_ptr<Frame>>(m, "Frame",
                                            "An RGB-D crop: depth (H, W) uint16 mm, rgb (H, W, 3) uint8 or None, "
                                            "mask (H, W) uint8 (255 = object), top_left (x, y) in the full frame.")
      .def(py::init([](const py::array& depth, const py::object& rgb, const py::object& mask,
                       std::pair<int, int> top_left, const std::string& name) {
             auto f = std::make_shared<Frame>();
             f->depth = matView<std::uint16_t>(depth, 1, "depth").clone();
             if (!rgb.is_none()) f->color = bgrFromRgb(rgb.cast<py::array>(), "rgb");
             f->mask = mask.is_none() ? cv::Mat(f->depth.size(), CV_8UC1, cv::Scalar(255))
                                      : matView<std::uint8_t>(mask.cast<py::array>(), 1, "mask").clone();
             if ((!f->color.empty() && f->color.size() != f->depth.size()) || f->mask.size() != f->depth.size())
               throw py::value_error("depth, rgb and mask must have the same height and width");
             f->top_left = cv::Point(top_left.first, top_left.second);
             f->has_location = true;
             if (!name.empty()) {
               const auto id = frames::parseFrameId(name);
               if (!id) throw py::value_error("name: not <category>_<instance>_<video>_<frame>: " + name);
               f->id = *id;
             }
             return f;
           }),
           py::arg("depth"), py::arg("rgb") = py::none(), py::arg("mask") = py::none(),
           py::arg("top_left") = std::pair<int, int>(0, 0), py::arg("name") = "",
           "A frame from arrays (copied): depth (H, W) uint16 mm; rgb (H, W, 3) uint8 RGB; mask (H, W) uint8 "
           "(default: all object).")
      .def_property_readonly("depth", [](py::object self) { return matArray(self.cast<Frame&>().depth, self); })
      .def_property_readonly("rgb", [](py::object self) { return matArray(self.cast<Frame&>().color, self, true); })
      .def_property_readonly("mask", [](py::object self) { return matArray(self.cast<Frame&>().mask, self); })
      .def_property_readonly("top_left", [](const Frame& f) { return std::make_pair(f.top_left.x, f.top_left.y); })
      .def_property_readonly("name", [](const Frame& f) { return f.id.category.empty() ? std::string() : f.id.name(); })
      .def_property_readonly("category", [](const Frame& f) { return f.id.category; })
      .def_property_readonly("instance", [](const Frame& f) { return f.id.category.empty() ? std::string() : f.id.instanceName(); })
      .def_property_readonly("warnings", [](const Frame& f) { return f.warnings; })
      .def("__repr__", [](const Frame& f) {
        return "<kdes.Frame " + (f.id.category.empty() ? std::string("(unnamed)") : f.id.name()) + " " +
               std::to_string(f.width()) + "x" + std::to_string(f.height()) + (f.hasColor() ? " rgb" : " depth-only") + ">";
      });

  m.def(
      "load_frame",
      [](const std::string& path) {
        namespace fs = std::filesystem;
        std::string stem;
        frames::FrameFileKind kind;
        bool full = false;
        const std::string file = fs::path(path).filename().string();
        if (!frames::splitFrameFileName(file, stem, kind, full))
          throw py::value_error(path + ": not a frame file (<category>_<instance>_<video>_<frame>_depthcrop.png, _crop.png, "
                                       "_maskcrop.png or _loc.txt)");
        const frames::FramePaths p = frames::FramePaths::forCrop(fs::path(path).parent_path().string(), stem);
        py::gil_scoped_release release;
        return std::make_shared<Frame>(frames::loadFrame(p));
      },
      py::arg("path"), "Loads a frame from any of its files (frames::loadFrame: the depth crop, colour, mask, location).");

  m.def(
      "back_project",
      [](const Frame& f, bool apply_mask) {
        pcl::PointCloud<pcl::PointXYZRGB> cloud;
        geometry::BackProjectionOptions opt;
        opt.apply_mask = apply_mask;
        {
          py::gil_scoped_release release;
          geometry::backProject(f, geometry::Intrinsics(), cloud, opt);
        }
        py::array_t<float> out({static_cast<py::ssize_t>(cloud.height), static_cast<py::ssize_t>(cloud.width),
                                static_cast<py::ssize_t>(3)});
        float* o = out.mutable_data();
        for (std::size_t i = 0; i < cloud.size(); ++i) {
          o[3 * i] = cloud[i].x, o[3 * i + 1] = cloud[i].y, o[3 * i + 2] = cloud[i].z;
        }
        return out;
      },
      py::arg("frame"), py::arg("apply_mask") = false,
      "The organised cloud of a frame: (H, W, 3) float32, metres, camera axes, NaN where no depth (or outside the "
      "mask with apply_mask), with the dataset's intrinsics (f = 570.3 px, centre (320, 240)).");
}

void bindDescriptors(py::module_& m) {
  py::class_<PyLocalDescriptors>(m, "LocalDescriptors", "Local descriptors of one frame (views, no copy).")
      .def_property_readonly("features",
                             [](py::object self) {
                               const auto& d = *self.cast<PyLocalDescriptors&>().d;
                               const auto n = static_cast<py::ssize_t>(d.values.cols()), k = static_cast<py::ssize_t>(d.values.rows());
                               return view(d.values.data(), {n, k}, {k * 4, 4}, self);
                             })
      .def_property_readonly("positions",
                             [](py::object self) {
                               const auto& d = *self.cast<PyLocalDescriptors&>().d;
                               const auto n = static_cast<py::ssize_t>(d.positions.cols());
                               return view(d.positions.data(), {n, 2}, {8, 4}, self);
                             })
      .def_property_readonly("image_size", [](const PyLocalDescriptors& p) { return std::make_pair(p.d->image_width, p.d->image_height); })
      .def("__len__", [](const PyLocalDescriptors& p) { return p.d->size(); });

  bindImageDescriptor<image::GradientKDES>(m, "GradientKDES", "depth-gradient", &pipeline::PipelineConfig::depth_gradient,
                                           "Gradient kernel descriptor (200-dim per 16 x 16 patch every 8 px).");
  bindImageDescriptor<image::LBPKDES>(m, "LBPKDES", "depth-lbp", &pipeline::PipelineConfig::depth_lbp,
                                      "Local binary pattern kernel descriptor.");
  bindImageDescriptor<image::ColorKDES>(m, "ColorKDES", "color", &pipeline::PipelineConfig::color,
                                        "Colour kernel descriptor (of an RGB image).");
  bindCloudDescriptor<pipeline::DescriptorType::Size>(m, "SizeKDES", "Size kernel descriptor of an organised cloud.");
  bindCloudDescriptor<pipeline::DescriptorType::KPCA>(m, "KPCAShape", "Kernel PCA shape descriptor of an organised cloud.");
  bindCloudDescriptor<pipeline::DescriptorType::Spin>(
      m, "SpinKDES", "Spin kernel descriptor of an organised cloud (normals: normals={...} keyword).");

  m.def(
      "covariance_descriptor",
      [](const Frame& f, const std::string& features, const py::kwargs& kw) {
        py::dict params(kw);
        params["features"] = features;
        const pipeline::PipelineConfig c = configWith("covariance", py::kwargs(params));
        std::string why;
        Eigen::VectorXf v;
        {
          py::gil_scoped_release release;
          v = computeCovarianceDescriptor(f, c.covariance.features, c.covariance.options, &why);
        }
        if (!why.empty()) throw py::value_error(f.id.name() + ": covariance descriptor: " + why);
        return owned(std::move(v), [](const Eigen::VectorXf& h, py::capsule cap) {
          return view(h.data(), {static_cast<py::ssize_t>(h.size())}, {4}, cap);
        });
      },
      py::arg("frame"), py::arg("features") = "PCIMIDNKk",
      "Log-covariance descriptor of a frame (float32 vector); keyword arguments: the \"covariance\" config section.");
}

}  // namespace kdes::python

PYBIND11_MODULE(_kdes, m) {
  namespace py = pybind11;
  m.doc() = "kdes: depth kernel descriptors and covariance descriptors for RGB-D object recognition";
  m.attr("__version__") = KDES_VERSION_STRING;
  static py::exception<kdes::frames::FrameError> frame_error(m, "FrameError", PyExc_RuntimeError);
  static py::exception<kdes::io::ModelFileError> model_error(m, "ModelFileError", PyExc_RuntimeError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const kdes::frames::FrameError& e) {
      frame_error(e.what());
    } catch (const kdes::io::ModelFileError& e) {
      model_error(e.what());
    }
  });
  kdes::python::bindFrames(m);
  kdes::python::bindDescriptors(m);
  kdes::python::bindPipeline(m);
}
