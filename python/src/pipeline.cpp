// The kdes Python module, pipeline side: FeatureExtractor (codebooks.h5 -> object-level
// features of a frame), Recognizer (a model file), FeatureStore (features.h5 as NumPy
// arrays, no copy), and the tools' runs: extract() (kdes_extract: pipeline::extractStore),
// train() (kdes_train: eval/store_training.h), predict_inputs() (kdes_predict:
// eval/batch_prediction.h).
#include <filesystem>
#include <optional>

#include "common.h"
#include "kdes/eval/batch_prediction.h"
#include "kdes/eval/evaluation.h"
#include "kdes/eval/frame_selection.h"
#include "kdes/eval/store_training.h"
#include "kdes/io/model_archive.h"
#include "kdes/pipeline/extractor.h"
#include "kdes/pipeline/feature_store.h"
#include "kdes/pipeline/recognizer.h"
#include "kdes/pipeline/store_extraction.h"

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


/// Descriptor names (a list or a comma-separated string) as one comma-separated list.
std::string descriptorListArg(const py::object& descriptors) {
  if (descriptors.is_none()) return {};
  if (py::isinstance<py::str>(descriptors)) return descriptors.cast<std::string>();
  std::string list;
  for (const auto& d : descriptors.cast<std::vector<std::string>>()) list += (list.empty() ? "" : ",") + d;
  return list;
}

std::vector<pipeline::DescriptorType> typesArg(const py::object& descriptors, const std::string& fallback) {
  return pipeline::parseDescriptorList(descriptors.is_none() ? fallback : descriptorListArg(descriptors));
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
         std::uint64_t seed, const std::string& label, const py::object& save_model, const std::string& block_weights,
         const std::string& block_weight_grid, const std::string& block_normalization, const std::string& combination,
         int only_trial, bool train_cv, int max_categories) -> py::object {
        // kdes_train's calls (eval/store_training.h) with its defaults.
        eval::StoreTrainingOptions o;
        o.descriptors = descriptorListArg(descriptors);
        o.protocol = protocol.is_none() ? std::string() : protocol.cast<std::string>();
        o.label = label;
        o.combine = combine;
        o.trials = trials;
        o.seed = seed;
        o.block_weights = block_weights;
        o.block_weight_grid = block_weight_grid;
        o.classifier.block_normalization = block_normalization;
        o.classifier.combination = combination;
        o.only_split = only_trial;
        o.train_cv = train_cv;
        o.max_categories = max_categories;
        std::optional<eval::StoreTraining> run;
        if (py::isinstance<PyStore>(store)) {
          // The calls move the features out: a copy, so the arrays of a FeatureStore object stay valid.
          const PyStore& st = store.cast<PyStore&>();
          py::gil_scoped_release release;
          run.emplace(eval::storeTraining(*st.s, st.path, o));
        } else {
          o.features = store.cast<std::string>();
          py::gil_scoped_release release;
          run.emplace(eval::openStoreTraining(o));
        }
        // A model only where save_model says (kdes_train saves one beside the store by default).
        run->model_path = save_model.is_none() ? std::string() : save_model.cast<std::string>();
        if (!o.protocol.empty()) {
          nlohmann::json j;
          {
            py::gil_scoped_release release;
            j = eval::toJson(eval::evaluateStore(*run));
          }
          return fromJson(j);
        }
        std::shared_ptr<pipeline::Recognizer> rec;
        {
          py::gil_scoped_release release;
          rec = std::make_shared<pipeline::Recognizer>(eval::trainStoreModel(*run).recognizer);
        }
        return py::cast(rec);
      },
      py::arg("store"), py::arg("protocol") = "instance-lso", py::arg("descriptors") = py::none(),
      py::arg("combine") = false, py::arg("trials") = 10, py::arg("seed") = 1, py::arg("label") = "",
      py::arg("save_model") = py::none(), py::arg("block_weights") = "", py::arg("block_weight_grid") = "",
      py::arg("block_normalization") = "l2", py::arg("combination") = "concatenation", py::arg("only_trial") = 0,
      py::arg("train_cv") = false, py::arg("max_categories") = 0,
      "protocol: trains and tests under it (kdes_train --protocol; eval::evaluateStore) and returns the metrics dict "
      "(kdes_train --json). protocol=None: trains a Recognizer on every frame (kdes_train --save-model; "
      "eval::trainStoreModel, codebooks.h5 beside the store), saved to save_model when given. store: a FeatureStore "
      "or the path of features.h5 (or its folder). The other arguments are kdes_train's flags (block_weights='auto' "
      "or 'size=2,spin=0.5', ...).");

  m.def(
      "predict_inputs",
      [](const std::shared_ptr<pipeline::Recognizer>& rec, const std::vector<std::string>& inputs,
         const std::vector<std::string>& categories, const std::vector<std::string>& instances,
         const std::vector<int>& videos, int subsample, const std::string& pcd_axes, bool evaluate) {
        eval::PredictionInputOptions po;
        po.filter.categories = categories;
        po.filter.instances = instances;
        po.filter.videos = videos;
        po.filter.subsample = subsample;
        po.pcd_axes = pcd_axes;
        std::vector<eval::PredictionOutcome> outcomes;
        std::optional<eval::PredictionAccuracy> acc;
        {
          py::gil_scoped_release release;
          outcomes = eval::predictInputs(*rec, eval::predictionInputs(inputs, *rec, po));
          if (evaluate) acc = eval::predictionAccuracy(*rec, outcomes);
        }
        py::list predictions;
        py::dict failed;
        for (const auto& o : outcomes)
          if (o.failed)
            failed[py::str(o.name)] = o.error;
          else
            predictions.append(fromJson(eval::predictionJson(o)));
        py::dict out;
        out["predictions"] = predictions;
        out["failed"] = failed;
        if (acc) {
          out["accuracy"] = acc->confusion.accuracy();
          out["summary"] = eval::accuracySummary(*acc);
        }
        return out;
      },
      py::arg("model"), py::arg("inputs"), py::arg("category") = std::vector<std::string>{},
      py::arg("instance") = std::vector<std::string>{}, py::arg("video") = std::vector<int>{}, py::arg("subsample") = 1,
      py::arg("pcd_axes") = "auto", py::arg("evaluate") = false,
      "What kdes_predict does (eval/batch_prediction.h): inputs are dataset folders (filtered by category, instance, "
      "video, subsample), frame files or .pcd clouds. Returns {'predictions': [kdes_predict --json lines as dicts], "
      "'failed': {input: reason}} and with evaluate=True 'accuracy' (0..1) and 'summary' (what --evaluate prints).");

  m.def(
      "extract",
      [](const std::string& dataset, const std::string& output, const py::object& descriptors, const py::object& config,
         const std::vector<std::string>& categories, const std::vector<std::string>& instances,
         const std::vector<int>& videos, int subsample, const std::string& stage, const std::string& codebooks,
         const std::string& shard, int threads, int batch, bool fail_on_error) {
        frames::DatasetFilter filter;
        filter.categories = categories;
        filter.instances = instances;
        filter.videos = videos;
        filter.subsample = subsample;
        const auto types = typesArg(descriptors, "depth");
        pipeline::PipelineConfig cfg;
        if (py::isinstance<py::str>(config))
          cfg = pipeline::loadConfigFile(config.cast<std::string>());
        else if (!config.is_none())
          cfg = pipeline::configFromJson(toJson(config));
        pipeline::StoreExtractionOptions so;
        so.stage = stage;
        so.codebooks_from = codebooks;
        so.features.output_dir = output;
        so.features.threads = threads;
        so.features.batch_size = batch;
        so.features.fail_on_error = fail_on_error;
        if (!shard.empty()) pipeline::parseShard(shard, so.features.shard_index, so.features.shard_count);
        pipeline::StoreExtractionResult r;
        {
          py::gil_scoped_release release;
          r = pipeline::extractStore(eval::selectFrames(dataset, filter), cfg, types, so);
        }
        py::dict out;
        out["codebooks"] = r.codebooks_path;
        if (r.features_run) {
          const auto& s = r.summary;
          out["store"] = s.merged ? py::cast(s.store_path) : py::none();
          out["computed"] = s.computed;
          out["failed"] = s.failed;
          out["already_done"] = s.already_done;
          out["failed_total"] = s.failed_total;
          out["total"] = s.total;
          out["merged"] = s.merged;
        }
        return out;
      },
      py::arg("dataset"), py::arg("output"), py::arg("descriptors") = "depth", py::arg("config") = py::none(),
      py::arg("category") = std::vector<std::string>{}, py::arg("instance") = std::vector<std::string>{},
      py::arg("video") = std::vector<int>{}, py::arg("subsample") = 1, py::arg("stage") = "all",
      py::arg("codebooks") = "", py::arg("shard") = "", py::arg("threads") = 0, py::arg("batch") = 32,
      py::arg("fail_on_error") = false,
      "What kdes_extract does (pipeline::extractStore): codebooks then features into output (features.h5, "
      "codebooks.h5, parts/). config: a JSON/YAML file or a dict of parameters. Returns the run's summary "
      "(store: the features.h5 path once merged).");
}

}  // namespace kdes::python
