#pragma once
// Shared by the two translation units of the kdes Python module: conversions between
// NumPy arrays, OpenCV matrices, Eigen matrices and JSON.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <Eigen/Core>
#include <memory>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <string>

#include "kdes/core/local_descriptors.h"
#include "kdes/frames/rgbd_frame.h"
#include "kdes/pipeline/config.h"

namespace kdes::python {
namespace py = pybind11;

/// Python object (dict, list, numbers, strings) -> JSON, through Python's json module.
inline nlohmann::json toJson(py::handle obj) {
  const std::string s = py::module_::import("json").attr("dumps")(obj).cast<std::string>();
  return nlohmann::json::parse(s);
}
inline py::object fromJson(const nlohmann::json& j) { return py::module_::import("json").attr("loads")(j.dump()); }

/// The parameters of one config section ("depth-gradient", "spin", ...) from keyword
/// arguments, over the package defaults (pipeline::configFromJson: unknown names and
/// wrong types are ValueError naming them).
inline pipeline::PipelineConfig configWith(const std::string& section, const py::kwargs& kw) {
  nlohmann::json j = nlohmann::json::object();
  if (kw.size() > 0) j[section] = toJson(kw);
  return pipeline::configFromJson(j);
}

/// A read-only NumPy view of memory owned by `owner` (kept alive by the array).
template <typename T>
py::array view(const T* data, std::vector<py::ssize_t> shape, std::vector<py::ssize_t> strides_bytes, py::handle owner) {
  py::array a(py::dtype::of<T>(), std::move(shape), std::move(strides_bytes), data, owner);
  py::detail::array_proxy(a.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
  return a;
}

/// A NumPy array owning a moved-in C++ object (no copy): `make` returns the view.
template <typename Holder, typename Make>
py::array owned(Holder&& value, Make make) {
  auto* h = new std::decay_t<Holder>(std::forward<Holder>(value));
  py::capsule cap(h, [](void* p) { delete static_cast<std::decay_t<Holder>*>(p); });
  return make(*h, cap);
}

/// cv::Mat view (no copy) of a C-contiguous NumPy array of dtype T with 2 dims, or 3 with
/// `channels` in the last; throws ValueError otherwise. The array must outlive the Mat.
template <typename T>
cv::Mat matView(const py::array& a, int channels, const char* what) {
  if (!py::isinstance<py::array_t<T>>(a))
    throw py::value_error(std::string(what) + ": expected dtype " + std::string(py::str(py::dtype::of<T>())) +
                          ", got " + std::string(py::str(a.dtype())));
  const bool ok = channels == 1 ? a.ndim() == 2 : (a.ndim() == 3 && a.shape(2) == channels);
  if (!ok)
    throw py::value_error(std::string(what) + ": expected shape (H, W" + (channels == 1 ? "" : ", " + std::to_string(channels)) +
                          "), got " + std::string(py::str(py::getattr(a, "shape"))));
  if (!(a.flags() & py::array::c_style))
    throw py::value_error(std::string(what) + ": the array must be C-contiguous (np.ascontiguousarray)");
  const int type = CV_MAKETYPE(cv::DataType<T>::depth, channels);
  return cv::Mat(static_cast<int>(a.shape(0)), static_cast<int>(a.shape(1)), type, const_cast<void*>(a.data()));
}

/// LocalDescriptors as Python sees them: features (N, dim) and positions (N, 2) views.
struct PyLocalDescriptors {
  std::shared_ptr<LocalDescriptors> d;
};

void bindFrames(py::module_& m);
void bindDescriptors(py::module_& m);
void bindPipeline(py::module_& m);

}  // namespace kdes::python
