// The kdes Python module, pipeline side: FeatureExtractor (codebooks.h5 -> object-level
// features of a frame), Recognizer (a model file), FeatureStore (features.h5 as NumPy
// arrays, no copy) and train() (eval::evaluate for a protocol, eval::trainRecognizer for
// a model).
#include <filesystem>

#include "common.h"
#include "kdes/eval/evaluation.h"
#include "kdes/eval/training.h"
#include "kdes/io/model_archive.h"
#include "kdes/pipeline/extractor.h"
#include "kdes/pipeline/feature_store.h"
#include "kdes/pipeline/recognizer.h"
#include "kdes/version.h"

namespace kdes::python {
namespace {

using Frame = frames::RGBDFrame;

/// Object-level vectors by descriptor name -> {name: (D,) float32 array owning its data}.
py::dict featureDict(std::map<std::string, Eigen::VectorXf>&& feats) {
  py::dict out;
  for (auto& [name, v] : feats)
    out[py::str(name)] = owned(std::move(v), [](const Eigen::VectorXf& h, py::capsule cap) {
      return view(h.data(), {static_cast<py::ssize_t>(h.size())}, {4}, cap);
    });
  return out;
}

std::vector<pipeline::DescriptorType> typesArg(const py::object& descriptors, const std::string& fallback) {
  if (descriptors.is_none()) return pipeline::parseDescriptorList(fallback);
  if (py::isinstance<py::str>(descriptors)) return pipeline::parseDescriptorList(descriptors.cast<std::string>());
  std::string list;
  for (const auto& d : descriptors.cast<std::vector<std::string>>()) list += (list.empty() ? "" : ",") + d;
  return pipeline::parseDescriptorList(list);
}

std::vector<std::string> namesArg(const py::object& descriptors) {
  if (descriptors.is_none()) return {};
  if (py::isinstance<py::str>(descriptors)) {
    std::vector<std::string> out;
    for (auto t : pipeline::parseDescriptorList(descriptors.cast<std::string>())) out.push_back(pipeline::descriptorName(t));
    return out;
  }
  return descriptors.cast<std::vector<std::string>>();
}

/// features.h5 in Python: the store, shared by the arrays that view its matrices.
struct PyStore {
  std::shared_ptr<pipeline::FeatureStore> s;
  std::string path;
};

/// (N, D) float32 arrays by descriptor -> pipeline::FeatureSet (D x N each; copied).
pipeline::FeatureSet featureSetArg(const py::dict& X) {
  pipeline::FeatureSet out;
  for (auto item : X) {
    const std::string name = item.first.cast<std::string>();
    auto a = py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(item.second);
    if (!a) throw py::value_error(name + ": expected a float32 array");
    if (a.ndim() == 1) a = a.reshape({static_cast<py::ssize_t>(1), a.shape(0)});
    if (a.ndim() != 2) throw py::value_error(name + ": expected (N, D) or (D,)");
    const auto n = a.shape(0), d = a.shape(1);
    Eigen::MatrixXf m(d, n);  // row-major (N, D) = column-major D x N
    std::copy(a.data(), a.data() + n * d, m.data());
    out.emplace(name, std::move(m));
  }
  return out;
}

py::list predictionsList(const std::vector<pipeline::Prediction>& ps) {
  py::list out;
  for (const auto& p : ps) out.append(py::make_tuple(p.label, p.score));
  return out;
}

}  // namespace

void bindPipeline(py::module_& m) {
  py::class_<pipeline::FeatureExtractor, std::shared_ptr<pipeline::FeatureExtractor>>(
      m, "FeatureExtractor", "Object-level features of frames with the codebooks of a kdes_extract folder.")
      .def(py::init([](const std::string& codebooks, const py::object& descriptors) {
             namespace fs = std::filesystem;
             const std::string path = fs::is_directory(codebooks) ? (fs::path(codebooks) / "codebooks.h5").string() : codebooks;
             const io::ModelArchive a = io::ModelArchive::load(path);
             if (!a.contains("config")) throw py::value_error(path + ": not a codebook file of kdes_extract (no config entry)");
             const nlohmann::json stored = a.getJson("config");
             const pipeline::PipelineConfig config = pipeline::configFromJson(stored.at("config"));
             const auto types = typesArg(descriptors, stored.at("descriptors").get<std::string>());
             if (const std::string why = pipeline::codebookMismatch(stored, types, config); !why.empty())
               throw py::value_error(path + ": the codebooks do not fit: " + why);
             return std::make_shared<pipeline::FeatureExtractor>(config, types, pipeline::loadCodebooks(a, types, config));
           }),
           py::arg("codebooks"), py::arg("descriptors") = py::none(),
           "codebooks: codebooks.h5 or its folder; descriptors: names (list or comma-separated), default: all of "
           "the file's.")
      .def(
          "extract",
          [](const pipeline::FeatureExtractor& self, const Frame& f) {
            std::map<std::string, Eigen::VectorXf> feats;
            {
              py::gil_scoped_release release;
              feats = self(f);
            }
            return featureDict(std::move(feats));
          },
          py::arg("frame"), "{descriptor: (D,) float32}: the EMK-pooled (or covariance) vectors, not power-transformed.")
      .def_property_readonly("descriptors", [](const pipeline::FeatureExtractor& self) {
        return pipeline::joinDescriptorNames(self.local().types());
      });

  py::class_<pipeline::Recognizer, std::shared_ptr<pipeline::Recognizer>>(m, "Recognizer",
                                                                          "A trained recogniser (kdes_train --save-model).")
      .def_static(
          "load",
          [](const std::string& path) {
            py::gil_scoped_release release;
            return std::make_shared<pipeline::Recognizer>(pipeline::Recognizer::load(path));
          },
          py::arg("path"))
      .def("save", &pipeline::Recognizer::save, py::arg("path"))
      .def_property_readonly("classes", [](const pipeline::Recognizer& r) { return r.classifier().classes(); })
      .def_property_readonly("label_kind", &pipeline::Recognizer::labelKind)
      .def_property_readonly("descriptors", [](const pipeline::Recognizer& r) { return pipeline::joinDescriptorNames(r.types()); })
      .def_property_readonly("training", [](const pipeline::Recognizer& r) { return fromJson(r.training()); })
      .def(
          "predict",
          [](const pipeline::Recognizer& r, const Frame& f) {
            pipeline::Prediction p;
            {
              py::gil_scoped_release release;
              p = r.predict(f);
            }
            return py::make_tuple(p.label, p.score);
          },
          py::arg("frame"), "(label, score) of a frame.")
      .def(
          "scores",
          [](const pipeline::Recognizer& r, const Frame& f) {
            pipeline::Prediction p;
            {
              py::gil_scoped_release release;
              p = r.predict(f);
            }
            py::dict out;
            for (std::size_t k = 0; k < p.classes.size(); ++k) out[py::str(p.classes[k])] = p.scores[k];
            return out;
          },
          py::arg("frame"), "{class: score} of a frame (the linear SVMs' decision values).")
      .def(
          "predict_features",
          [](const pipeline::Recognizer& r, const py::dict& X) {
            const pipeline::FeatureSet fs = featureSetArg(X);
            std::vector<pipeline::Prediction> ps;
            {
              py::gil_scoped_release release;
              ps = r.predictFeatures(fs);
            }
            return predictionsList(ps);
          },
          py::arg("features"),
          "[(label, score)] for features computed elsewhere: {descriptor: (N, D) float32}, e.g. FeatureStore.features.");

  py::class_<PyStore>(m, "FeatureStore", "A feature store (features.h5); arrays are views of it, no copy.")
      .def_static(
          "load",
          [](const std::string& path, const py::object& descriptors) {
            namespace fs = std::filesystem;
            const std::string file = fs::is_directory(path) ? (fs::path(path) / "features.h5").string() : path;
            const auto names = namesArg(descriptors);
            py::gil_scoped_release release;
            return PyStore{std::make_shared<pipeline::FeatureStore>(pipeline::FeatureStore::load(file, names)), file};
          },
          py::arg("path"), py::arg("descriptors") = py::none(),
          "Loads features.h5 (or its folder), only the given descriptors' matrices (all when None).")
      .def_property_readonly("features",
                             [](py::object self) {
                               const auto& st = self.cast<PyStore&>();
                               py::dict out;
                               for (const auto& [name, mat] : st.s->features) {
                                 const auto n = static_cast<py::ssize_t>(mat.cols()), d = static_cast<py::ssize_t>(mat.rows());
                                 out[py::str(name)] = view(mat.data(), {n, d}, {d * 4, 4}, self);
                               }
                               return out;
                             })
      .def_property_readonly("frames",
                             [](const PyStore& st) {
                               std::vector<std::string> v;
                               for (const auto& f : st.s->frames) v.push_back(f.name());
                               return v;
                             })
      .def_property_readonly("labels",
                             [](const PyStore& st) {
                               std::vector<std::string> v;
                               for (const auto& f : st.s->frames) v.push_back(f.category);
                               return v;
                             },
                             "Category of each frame (row order).")
      .def_property_readonly("instance_labels",
                             [](const PyStore& st) {
                               std::vector<std::string> v;
                               for (const auto& f : st.s->frames) v.push_back(f.instanceName());
                               return v;
                             },
                             "Instance name of each frame (apple_1).")
      .def_property_readonly("videos",
                             [](const PyStore& st) {
                               py::array_t<int> v(static_cast<py::ssize_t>(st.s->frames.size()));
                               for (std::size_t i = 0; i < st.s->frames.size(); ++i) v.mutable_at(i) = st.s->frames[i].video;
                               return v;
                             })
      .def_property_readonly("failed_frames", [](const PyStore& st) { return st.s->failed_frames; })
      .def_property_readonly("config", [](const PyStore& st) { return fromJson(st.s->config); })
      .def_property_readonly("path", [](const PyStore& st) { return st.path; })
      .def("__len__", [](const PyStore& st) { return st.s->size(); });

  m.def(
      "train",
      [](const py::object& store, const py::object& protocol, const py::object& descriptors, bool combine, int trials,
         std::uint64_t seed, const std::string& label, const py::object& save_model) -> py::object {
        namespace fs = std::filesystem;
        std::shared_ptr<pipeline::FeatureStore> s;
        std::string file;
        if (py::isinstance<PyStore>(store)) {
          s = store.cast<PyStore&>().s;
          file = store.cast<PyStore&>().path;
        } else {
          const std::string p = store.cast<std::string>();
          file = fs::is_directory(p) ? (fs::path(p) / "features.h5").string() : p;
          py::gil_scoped_release release;
          s = std::make_shared<pipeline::FeatureStore>(pipeline::FeatureStore::load(file, namesArg(descriptors)));
        }
        // kdes_train's classifier settings (its defaults: l2 block normalisation, the seed).
        pipeline::ClassifierParams cp;
        cp.block_normalization = "l2";
        cp.seed = seed;
        cp.linear.rand_seed = static_cast<unsigned>(seed);
        if (s->config.contains("config")) cp.power = pipeline::configFromJson(s->config.at("config")).power;
        if (protocol.is_none()) {
          // A model on every frame (kdes_train --save-model): eval::trainRecognizer, with
          // the codebooks.h5 beside the store. It moves the features out: a copy of the
          // store, so the arrays of a FeatureStore object stay valid.
          eval::TrainOptions to;
          to.label = eval::parseLabelKind(label.empty() ? "category" : label);
          to.descriptors = namesArg(descriptors);
          to.classifier = cp;
          to.record = {{"features", fs::absolute(file).string()}, {"kdes_version", std::string("kdes ") + KDES_VERSION_STRING}};
          const std::string books = (fs::path(file).parent_path() / "codebooks.h5").string();
          const std::string model_path = save_model.is_none() ? std::string() : save_model.cast<std::string>();
          std::shared_ptr<pipeline::Recognizer> rec;
          {
            py::gil_scoped_release release;
            pipeline::FeatureStore copy = *s;
            rec = std::make_shared<pipeline::Recognizer>(eval::trainRecognizer(copy, books, to));
            if (!model_path.empty()) rec->save(model_path);
          }
          return py::cast(rec);
        }
        eval::EvaluationOptions o;
        o.protocol = protocol.cast<std::string>();
        o.descriptors = namesArg(descriptors);
        o.combine = combine;
        o.splits.trials = trials;
        o.splits.seed = seed;
        o.classifier = cp;
        if (!label.empty()) o.label = eval::parseLabelKind(label);
        nlohmann::json j;
        {
          py::gil_scoped_release release;
          j = eval::toJson(eval::evaluate(*s, o));
        }
        return fromJson(j);
      },
      py::arg("store"), py::arg("protocol") = "instance-lso", py::arg("descriptors") = py::none(),
      py::arg("combine") = false, py::arg("trials") = 10, py::arg("seed") = 1, py::arg("label") = "",
      py::arg("save_model") = py::none(),
      "protocol: trains and tests under it (eval::evaluate, kdes_train --protocol) and returns the metrics dict "
      "(kdes_train --json). protocol=None: trains a Recognizer on every frame (eval::trainRecognizer, kdes_train "
      "--save-model; codebooks.h5 beside the store), saved to save_model when given. store: a FeatureStore or the "
      "path of features.h5 (or its folder).");
}

}  // namespace kdes::python
